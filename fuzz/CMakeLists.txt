# libFuzzer targets for everything that decodes bytes from the bus or a file: the task-log
# reader, every message type's bounded decode and the config reader. Built only with -DFFRIG_FUZZ=ON and clang
# (scripts/fuzz.sh), under ASan and UBSan (the top-level CMakeLists adds them to every target).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FFRIG_FUZZ needs clang (libFuzzer): CXX=clang++-14 cmake -DFFRIG_FUZZ=ON")
endif()

foreach(target fuzz_task_log fuzz_messages fuzz_config)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ffrig_rig ffrig_warnings)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Writes the seed corpus: a task file built like the logger's, one genuine message per type,
# configs (the deep dotted key, array and inline table that crashed toml++).
add_executable(make_seed_corpus make_seed_corpus.cpp)
target_link_libraries(make_seed_corpus PRIVATE ffrig_rig ffrig_warnings)
target_include_directories(make_seed_corpus PRIVATE ${PROJECT_SOURCE_DIR}/tests/rig_unit)
set_target_properties(fuzz_task_log fuzz_messages fuzz_config make_seed_corpus PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
