# ffrig_config: RigConfig (what a rig session is made of), its TOML file <-> RigConfig (with --set
# overrides), and CSV export of signals.
add_library(ffrig_config src/rig_config.cpp src/config_file.cpp src/config_keys.cpp src/config_location.cpp src/toml_origins.cpp
            src/config_overrides.cpp src/csv.cpp
            src/install_layout.cpp src/toml_section.cpp src/toml_depth.cpp src/regular_file.cpp
            src/mimo_config.cpp src/mimo_config_file.cpp)
ffrig_public_headers(ffrig_config)
target_link_libraries(ffrig_config PUBLIC ffrig_core tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json PRIVATE ffrig_warnings)
# Relative, never absolute: a binary finds its data from its own folder (install_layout.hpp).
target_compile_definitions(ffrig_config PRIVATE FFRIG_BIN_TO_DATA_DIR="${FFRIG_BIN_TO_DATA_DIR}")
# RigConfig builds the reference and the loop model: no FMA contraction, as in core.
target_compile_options(ffrig_config PRIVATE -ffp-contract=off)

# The shipped data, in the build tree where an installed tree has it (build/share/ffrig/).
ffrig_ship_data(${CMAKE_CURRENT_SOURCE_DIR}/paper.toml)
install(FILES paper.toml DESTINATION ${FFRIG_INSTALL_DATADIR} COMPONENT runtime)
