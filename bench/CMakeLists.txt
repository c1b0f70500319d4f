# Benchmarks of the study's hot paths (Google Benchmark); scripts/bench_study.sh times the
# full default study.
if(NOT FFRIG_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(ffrig-bench-update update_bench.cpp)
target_link_libraries(ffrig-bench-update PRIVATE ffrig_engine benchmark::benchmark ffrig_warnings)
# Cost of authenticating a message (rig/auth.hpp) against encoding it.
add_executable(ffrig-bench-auth auth_bench.cpp)
target_link_libraries(ffrig-bench-auth PRIVATE ffrig_rig benchmark::benchmark ffrig_warnings)
# What a forged message costs a receiver (the bound filter, the Verifier) against a genuine one.
add_executable(ffrig-bench-forged forged_bench.cpp)
target_link_libraries(ffrig-bench-forged PRIVATE ffrig_rig benchmark::benchmark ffrig_warnings)
# The rational basis's fast path against its reference (ratios printed at the end).
add_executable(ffrig-bench-rational rational_bench.cpp)
target_link_libraries(ffrig-bench-rational PRIVATE ffrig_engine benchmark::benchmark ffrig_warnings)
