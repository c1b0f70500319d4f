# The study's tests: a reduced Monte Carlo study checked against the paper's claims and Table I
# (label `study`), and slice/merge/thread determinism.
add_executable(ffrig_study_tests study_test.cpp flexibility_test.cpp update_warnings_test.cpp
               statistics_test.cpp disagreement_test.cpp cff_response_test.cpp
               cff_response_csv_test.cpp)
target_link_libraries(ffrig_study_tests PRIVATE ffrig_study_io nlohmann_json::nlohmann_json GTest::gtest_main
                                                ffrig_warnings)
# cff_response_test.cpp loads examples/two_mass/stage.toml.
target_compile_definitions(ffrig_study_tests PRIVATE FFRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ffrig_study_tests PROPERTIES LABELS study ENVIRONMENT "${FFRIG_TEST_DATA_ENV}"
                     DISCOVERY_TIMEOUT 60)

# The speed yardstick of scripts/bench_study.sh must keep computing the study it stands for:
# a reduced run (m = 20, 3 updates) whose m1/prop/opt means lie within 5 standard errors of
# theta0 (the script exits 1 otherwise).
add_test(NAME numpy_yardstick_is_unbiased
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/bench/numpy_study.py --check)
set_tests_properties(numpy_yardstick_is_unbiased PROPERTIES LABELS study TIMEOUT 120)

# ffrig-study --evaluate-on end to end (task flexibility against ILC): outputs written, the
# study's own outputs unchanged by it, a missing reference file refused.
add_test(NAME study_evaluate_on
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/evaluate_on_test.sh $<TARGET_FILE:ffrig-study>
                 ${PROJECT_SOURCE_DIR}/study/references)
set_tests_properties(study_evaluate_on PROPERTIES LABELS study TIMEOUT 300)

# Every alarm at its level (issue 31): rejection counts over 400 realizations of three stages in
# the model set against binomial bounds (alarm_calibration.hpp). Slow: ~ 8000 updates.
add_executable(ffrig_alarm_calibration_tests alarm_calibration_test.cpp)
target_compile_definitions(ffrig_alarm_calibration_tests PRIVATE
                           FFRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(ffrig_alarm_calibration_tests PRIVATE ffrig_study ffrig_config
                      GTest::gtest_main ffrig_warnings)
# One ctest entry (gtest_discover_tests cannot pass the two labels through): three stages, ~80 s.
add_test(NAME alarm_calibration COMMAND ffrig_alarm_calibration_tests)
set_tests_properties(alarm_calibration PROPERTIES LABELS "study;slow" TIMEOUT 900
                     ENVIRONMENT "${FFRIG_TEST_DATA_ENV}")

# Issue 25: the rational basis's coverage and Table I on examples/two_mass/stage.toml at
# m = 1000 (m2, prop, opt; 4 updates): its own binary, label slow (one label: a list does not
# survive gtest_discover_tests).
add_executable(ffrig_rational_study_tests rational_coverage_test.cpp)
target_link_libraries(ffrig_rational_study_tests PRIVATE ffrig_study GTest::gtest_main ffrig_warnings)
target_compile_definitions(ffrig_rational_study_tests PRIVATE FFRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(ffrig_rational_study_tests PROPERTIES LABELS slow TIMEOUT 1200
                     DISCOVERY_TIMEOUT 60)

# Issue 26: the multi-axis study's engine and files on the H-drive of tests/unit/mimo_setup.hpp
# (label study), and its coverage of every update at m = 1000 (label slow, its own binary).
add_executable(ffrig_mimo_study_tests mimo_study_test.cpp)
target_include_directories(ffrig_mimo_study_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
target_link_libraries(ffrig_mimo_study_tests PRIVATE ffrig_study_io ffrig_study_figures
                      nlohmann_json::nlohmann_json GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_mimo_study_tests PROPERTIES LABELS study DISCOVERY_TIMEOUT 60)
add_executable(ffrig_mimo_study_mc_tests mimo_study_coverage_test.cpp)
target_include_directories(ffrig_mimo_study_mc_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
target_link_libraries(ffrig_mimo_study_mc_tests PRIVATE ffrig_study GTest::gtest_main
                      ffrig_warnings)
gtest_discover_tests(ffrig_mimo_study_mc_tests PROPERTIES LABELS slow TIMEOUT 900
                     DISCOVERY_TIMEOUT 60)
