include(GoogleTest)

# Fast unit tests of the math: one executable, one <unit>_test.cpp per unit.
file(GLOB FFRIG_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
# The rational basis's Monte Carlo coverage (issue 25) takes minutes: its own binary, label slow.
list(FILTER FFRIG_UNIT_TESTS EXCLUDE REGEX "rational_covariance_test[.]cpp$")
# The multi-axis stage (issue 26): core only, its own binaries (unit; the Monte Carlo slow).
list(FILTER FFRIG_UNIT_TESTS EXCLUDE REGEX "mimo_[a-z_]*test[.]cpp$")
# mimo_loop_inverse_test.cpp tests a core-internal header (core/src).
add_executable(ffrig_mimo_tests unit/mimo_stage_test.cpp unit/mimo_loop_test.cpp
               unit/mimo_loop_inverse_test.cpp unit/mimo_estimator_test.cpp
               unit/mimo_pieces_test.cpp
               ${PROJECT_SOURCE_DIR}/controller/alloc_counter.cpp)
target_include_directories(ffrig_mimo_tests PRIVATE ${PROJECT_SOURCE_DIR}/controller
                           ${PROJECT_SOURCE_DIR}/core/src)
target_link_libraries(ffrig_mimo_tests PRIVATE ffrig_core ffrig_config GTest::gtest_main
                      ffrig_warnings)
gtest_discover_tests(ffrig_mimo_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
# The multi-axis config and the in-process engine on it (examples/gantry, tests/gantry).
add_executable(ffrig_mimo_config_tests unit/mimo_config_test.cpp unit/mimo_session_test.cpp
               unit/mimo_guard_test.cpp unit/mimo_rational_test.cpp)
target_compile_definitions(ffrig_mimo_config_tests PRIVATE FFRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(ffrig_mimo_config_tests PRIVATE ffrig_config ffrig_engine GTest::gtest_main
                      ffrig_warnings)
gtest_discover_tests(ffrig_mimo_config_tests PROPERTIES LABELS unit
                     ENVIRONMENT "${FFRIG_TEST_DATA_ENV}" DISCOVERY_TIMEOUT 60)
add_executable(ffrig_mimo_mc_tests unit/mimo_coverage_test.cpp)
target_link_libraries(ffrig_mimo_mc_tests PRIVATE ffrig_core ffrig_config GTest::gtest_main
                      ffrig_warnings)
gtest_discover_tests(ffrig_mimo_mc_tests PROPERTIES LABELS slow TIMEOUT 1200
                     DISCOVERY_TIMEOUT 60)
# A rational entry in a multi-axis stage: its coverage at a modest m (label slow).
add_executable(ffrig_mimo_rational_mc_tests unit/mimo_rational_coverage_test.cpp)
target_link_libraries(ffrig_mimo_rational_mc_tests PRIVATE ffrig_core ffrig_config
                      GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_mimo_rational_mc_tests PROPERTIES LABELS slow TIMEOUT 1800
                     DISCOVERY_TIMEOUT 60)
add_executable(ffrig_rational_mc_tests unit/rational_covariance_test.cpp)
target_link_libraries(ffrig_rational_mc_tests PRIVATE ffrig_core ffrig_config GTest::gtest_main
                      ffrig_warnings)
gtest_discover_tests(ffrig_rational_mc_tests PROPERTIES LABELS slow TIMEOUT 1200
                     DISCOVERY_TIMEOUT 60)
# The rational update's coverage under coloured noise (the fitted AR colour): label slow.
list(FILTER FFRIG_UNIT_TESTS EXCLUDE REGEX "rational_noise_colour_test[.]cpp$")
add_executable(ffrig_rational_colour_tests unit/rational_noise_colour_test.cpp)
target_link_libraries(ffrig_rational_colour_tests PRIVATE ffrig_core ffrig_config
                      GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_rational_colour_tests PROPERTIES LABELS slow TIMEOUT 1200
                     DISCOVERY_TIMEOUT 60)
# controller/alloc_counter.cpp: the controller's heap-call counter (malloc interposed), which
# allocation_test.cpp uses to prove the loop allocates nothing.
add_executable(ffrig_unit_tests ${FFRIG_UNIT_TESTS} ${PROJECT_SOURCE_DIR}/controller/alloc_counter.cpp)
target_include_directories(ffrig_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/controller)
# The examples the unit tests load (examples/own_stage/stage.toml: model_set_test.cpp).
target_compile_definitions(ffrig_unit_tests PRIVATE FFRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# ffrig_controller_node: the controller's parts (session_summary_test.cpp, task_loop_test.cpp, ...;
# those on a bus use LCM's memq:// provider, node_unit/memq_bus.hpp).
target_link_libraries(ffrig_unit_tests PRIVATE ffrig_core ffrig_config ffrig_fastpath ffrig_engine ffrig_rig GTest::gtest_main
                      ffrig_controller_node ffrig_warnings)
gtest_discover_tests(ffrig_unit_tests PROPERTIES LABELS unit ENVIRONMENT "${FFRIG_TEST_DATA_ENV}"
                     DISCOVERY_TIMEOUT 60)
# Unit tests of the rig's adapter library (bounded decoding, the task-log reader, confined file
# access): no network; one binary with the controller's heap counter (allocated_bytes.cpp).
file(GLOB FFRIG_RIG_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rig_unit/*_test.cpp)
add_executable(ffrig_rig_unit_tests ${FFRIG_RIG_UNIT_TESTS} rig_unit/allocated_bytes.cpp
               ${PROJECT_SOURCE_DIR}/controller/alloc_counter.cpp)
target_include_directories(ffrig_rig_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(ffrig_rig_unit_tests PRIVATE ffrig_rig GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_rig_unit_tests PROPERTIES LABELS unit
                     ENVIRONMENT "${FFRIG_TEST_DATA_ENV}" DISCOVERY_TIMEOUT 60)
# Unit tests of the processes' node libraries on LCM's memq:// provider: no network, no root
# (label unit; the whole binary runs in a few seconds).
file(GLOB FFRIG_NODE_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/node_unit/*_test.cpp)
add_executable(ffrig_node_unit_tests ${FFRIG_NODE_UNIT_TESTS})
target_link_libraries(ffrig_node_unit_tests PRIVATE ffrig_controller_node ffrig_status_node
                      ffrig_plant_node ffrig_logger_node ffrig_tuner_node ffrig_view_node ffrig_rig
                      GTest::gtest_main ffrig_warnings)
# The docs' channel table (docs/generated/channels.txt) is checked against the program's.
target_compile_definitions(ffrig_node_unit_tests PRIVATE FFRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ffrig_node_unit_tests PROPERTIES LABELS unit TIMEOUT 30
                     ENVIRONMENT "${FFRIG_TEST_DATA_ENV}" DISCOVERY_TIMEOUT 60)
add_subdirectory(integration)
add_subdirectory(import)
add_subdirectory(study)
add_subdirectory(install)
add_subdirectory(python)
add_subdirectory(figures)
add_subdirectory(launcher)
add_subdirectory(docs)
add_subdirectory(lint)
# Unit tests of the session report (ffrig-report's library): messages and real log files, no bus;
# and of the records it and the logger write (records/: index.json, a task end as JSON).
file(GLOB FFRIG_LAB_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lab_unit/*_test.cpp)
add_executable(ffrig_lab_unit_tests ${FFRIG_LAB_UNIT_TESTS})
target_link_libraries(ffrig_lab_unit_tests PRIVATE ffrig_session_report ffrig_records
                      GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_lab_unit_tests PROPERTIES LABELS unit
                     ENVIRONMENT "${FFRIG_TEST_DATA_ENV}" DISCOVERY_TIMEOUT 60)
