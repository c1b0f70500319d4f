# ffrig_study: the Monte Carlo engine of the paper's simulation study (no I/O).
add_library(ffrig_study src/monte_carlo.cpp src/statistics.cpp src/flexibility.cpp
            src/disagreement.cpp src/update_warnings.cpp src/alarm_calibration.cpp
            src/cff_response.cpp src/mimo_study.cpp)
target_include_directories(ffrig_study PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(ffrig_study PUBLIC ffrig_engine Threads::Threads PRIVATE ffrig_warnings)

# ffrig_study_io: its output files (CSV, JSON, Markdown) and the merge of slices.
add_library(ffrig_study_io src/outputs.cpp src/flexibility_outputs.cpp src/cff_response_csv.cpp
            src/mimo_outputs.cpp src/mimo_study_config.cpp)
# ffrig_session_report: the feedback checks as session.json has them (feedback_report.hpp).
target_link_libraries(ffrig_study_io PUBLIC ffrig_study ffrig_config
                      PRIVATE nlohmann_json::nlohmann_json ffrig_session_report ffrig_warnings)

# ffrig_study_figure_data: what Fig. 4-6 show (series, limits, ticks, labels); no drawing.
add_library(ffrig_study_figure_data src/figure_data.cpp)
target_link_libraries(ffrig_study_figure_data PUBLIC ffrig_study PRIVATE ffrig_config ffrig_warnings)

# ffrig_study_figures: Fig. 4-6 drawn by PLplot (memcairo) and written by libpng.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(PNG REQUIRED)
add_library(ffrig_study_figures src/figures.cpp src/png_file.cpp src/mimo_figures.cpp)
target_link_libraries(ffrig_study_figures PUBLIC ffrig_study_figure_data
                      PRIVATE PkgConfig::PLPLOT PNG::PNG ffrig_warnings)

# ffrig-alarm-calibration: the alarms' rejection rates on one stage (scripts/calibrate_alarms.sh).
add_executable(ffrig-alarm-calibration ffrig_alarm_calibration.cpp)
target_link_libraries(ffrig-alarm-calibration PRIVATE ffrig_study ffrig_config CLI11::CLI11
                      ffrig_warnings)

add_executable(ffrig-study ffrig_study.cpp)
# ffrig_session_report: the feedback checks it prints are those finish_study writes (computed once).
target_link_libraries(ffrig-study PRIVATE ffrig_study_io ffrig_study_figures ffrig_session_report
                      CLI11::CLI11 ffrig_warnings)
