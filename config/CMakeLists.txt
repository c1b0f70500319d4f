# ffrig_config: the rig's TOML file <-> RigConfig, and CSV export of signals.
add_library(ffrig_config src/config_file.cpp src/csv.cpp src/toml_section.cpp)
target_include_directories(ffrig_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffrig_config PUBLIC ffrig_core tomlplusplus::tomlplusplus PRIVATE ffrig_warnings)
target_compile_definitions(ffrig_config PUBLIC
  FFRIG_DEFAULT_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/paper.toml")
