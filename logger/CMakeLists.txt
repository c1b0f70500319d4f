# ffrig-logger: one standard LCM log file per task plus a JSON index.
add_executable(ffrig-logger ffrig_logger.cpp)
target_link_libraries(ffrig-logger PRIVATE ffrig_rig CLI11::CLI11 ffrig_warnings)
