# The importer's unit tests (no network, no processes): readers, checks, task file writer,
# export. The round trip through the real rig and SciPy's savemat is test_import_round_trip.py.
file(GLOB FFRIG_IMPORT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(ffrig_import_tests ${FFRIG_IMPORT_TESTS})
target_link_libraries(ffrig_import_tests PRIVATE ffrig_import ffrig_mcap ffrig_engine PkgConfig::MATIO
                      GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_import_tests PROPERTIES LABELS unit
                     ENVIRONMENT "${FFRIG_TEST_DATA_ENV}" DISCOVERY_TIMEOUT 60)
set_target_properties(ffrig_import_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                    ${CMAKE_CURRENT_BINARY_DIR})

# The round trip through the real rig (one logged task in a private network namespace), SciPy's
# savemat and h5py's v7.3; the command line's refusals. The Debian interpreter: numpy, scipy, h5py.
set(import_env "FFRIG_BIN=${CMAKE_BINARY_DIR}/bin" "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
               "FFRIG_BUILD_DIR=${CMAKE_BINARY_DIR}" "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME integration.import_round_trip
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/in_netns.sh /usr/bin/python3
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_import_round_trip.py)
set_tests_properties(integration.import_round_trip PROPERTIES LABELS integration TIMEOUT 90
                     ENVIRONMENT "${import_env}")
# A rational basis Cff = B/A (issue 25): a task of the two-mass stage logged by the rig, exported
# and imported back, gives its update and the in-process engine's; the refusals of a bad theta.
add_test(NAME integration.import_rational
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/in_netns.sh /usr/bin/python3
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_import_rational.py)
set_tests_properties(integration.import_rational PROPERTIES LABELS integration TIMEOUT 120
                     ENVIRONMENT "${import_env};FFRIG_TEST_BIN=${CMAKE_BINARY_DIR}/tests/integration")
add_test(NAME integration.import_refusals
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_import_refusals.py)
set_tests_properties(integration.import_refusals PROPERTIES LABELS integration TIMEOUT 60
                     ENVIRONMENT "${import_env}")
# ffrig-export: theta as JSON, a C header (compiled as C99 and run) and .mat (SciPy's loadmat).
add_test(NAME import.theta_export
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_theta_export.py)
set_tests_properties(import.theta_export PROPERTIES LABELS unit TIMEOUT 60
                     ENVIRONMENT "${import_env}")
