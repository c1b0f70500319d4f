# libFuzzer targets for everything that decodes bytes from the bus or a file: the task-log
# reader and every message type's bounded decode. Built only with -DFFRIG_FUZZ=ON and clang
# (scripts/fuzz.sh), under ASan and UBSan (the top-level CMakeLists adds them to every target).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FFRIG_FUZZ needs clang (libFuzzer): CXX=clang++-14 cmake -DFFRIG_FUZZ=ON")
endif()

foreach(target fuzz_task_log fuzz_messages)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ffrig_rig ffrig_warnings)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Writes the seed corpus: a task file built like the logger's and one genuine message per type.
add_executable(make_seed_corpus make_seed_corpus.cpp)
target_link_libraries(make_seed_corpus PRIVATE ffrig_rig ffrig_warnings)
target_include_directories(make_seed_corpus PRIVATE ${PROJECT_SOURCE_DIR}/tests/rig_unit)
set_target_properties(fuzz_task_log fuzz_messages make_seed_corpus PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
