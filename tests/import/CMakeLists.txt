# The importer's unit tests (no network, no processes): readers, checks, task file writer,
# export. The round trip through the real rig and SciPy's savemat is test_import_round_trip.py.
file(GLOB FFRIG_IMPORT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(ffrig_import_tests ${FFRIG_IMPORT_TESTS})
target_link_libraries(ffrig_import_tests PRIVATE ffrig_import PkgConfig::MATIO
                      GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_import_tests PROPERTIES LABELS unit
                     ENVIRONMENT "${FFRIG_TEST_DATA_ENV}" DISCOVERY_TIMEOUT 60)
set_target_properties(ffrig_import_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                    ${CMAKE_CURRENT_BINARY_DIR})
