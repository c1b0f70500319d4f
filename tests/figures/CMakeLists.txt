# The figures for any basis (pytest, Debian's interpreter: it has matplotlib): theta's units from
# the basis, the rig demo's figures for one parameter and for three with a theta0 entry of 0
# (unit: no process runs), and ffrig-study's Fig. 4-6 for the same bases (integration: it runs a
# small study).
set(figures_env "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "FFRIG_BIN=${CMAKE_BINARY_DIR}/bin"
    "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg")
add_test(NAME figures.any_basis
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_figure_labels.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_rig_report_figures.py)
set_tests_properties(figures.any_basis PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "${figures_env}")
# And the C++ figures' series against what study_plots.py plots from the same folder.
add_test(NAME integration.study_figures_any_basis
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_study_figures.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_study_figure_series.py)
set_tests_properties(integration.study_figures_any_basis PROPERTIES LABELS "integration;study"
                     TIMEOUT 300 ENVIRONMENT
                     "${figures_env};FFRIG_FIGURE_SERIES=$<TARGET_FILE:study_figure_series>")

# Fig. 4-6 in C++ (study/src/figure_data.cpp, figures.cpp): the data against their definitions,
# the drawing as PNG files of the right size with something drawn, failures named.
find_package(PNG REQUIRED)
add_executable(ffrig_figure_unit_tests figure_data_test.cpp figures_test.cpp
               instrument_figures_test.cpp)
target_link_libraries(ffrig_figure_unit_tests PRIVATE ffrig_study_figures ffrig_study_io PNG::PNG
                      GTest::gtest_main ffrig_warnings)
gtest_discover_tests(ffrig_figure_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The series of the C++ figures for a study folder, as JSON (test_study_figure_series.py).
add_executable(study_figure_series study_figure_series.cpp)
target_link_libraries(study_figure_series PRIVATE ffrig_study_figure_data ffrig_study_io
                      nlohmann_json::nlohmann_json ffrig_warnings)
set_target_properties(study_figure_series PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_CURRENT_BINARY_DIR})
