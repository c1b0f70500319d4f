# The study's tests: a reduced Monte Carlo study checked against the paper's claims and Table I
# (label `study`), and slice/merge/thread determinism.
add_executable(ffrig_study_tests study_test.cpp)
target_link_libraries(ffrig_study_tests PRIVATE ffrig_study_io GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_study_tests PROPERTIES LABELS study DISCOVERY_TIMEOUT 60)
