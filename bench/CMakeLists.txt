# Benchmarks of the study's hot paths (Google Benchmark); scripts/bench_study.sh times the
# full default study.
if(NOT FFRIG_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(ffrig-bench-update update_bench.cpp)
target_link_libraries(ffrig-bench-update PRIVATE ffrig_core benchmark::benchmark ffrig_warnings)
