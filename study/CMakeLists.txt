# ffrig_study: the Monte Carlo engine of the paper's simulation study (no I/O).
add_library(ffrig_study src/monte_carlo.cpp src/statistics.cpp src/flexibility.cpp
            src/disagreement.cpp)
target_include_directories(ffrig_study PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(ffrig_study PUBLIC ffrig_engine Threads::Threads PRIVATE ffrig_warnings)

# ffrig_study_io: its output files (CSV, JSON, Markdown) and the merge of slices.
add_library(ffrig_study_io src/outputs.cpp src/flexibility_outputs.cpp)
target_link_libraries(ffrig_study_io PUBLIC ffrig_study ffrig_config
                      PRIVATE nlohmann_json::nlohmann_json ffrig_warnings)

add_executable(ffrig-study ffrig_study.cpp)
target_link_libraries(ffrig-study PRIVATE ffrig_study_io CLI11::CLI11 ffrig_warnings)
