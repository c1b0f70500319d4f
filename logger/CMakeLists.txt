# ffrig_logger_node: task files, session log and index from the bus (LoggerNode).
add_library(ffrig_logger_node STATIC logger_node.cpp)
target_include_directories(ffrig_logger_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffrig_logger_node PUBLIC ffrig_rig PRIVATE ffrig_records ffrig_warnings)
# ffrig-logger: one standard LCM log file per task plus a JSON index.
add_executable(ffrig-logger ffrig_logger.cpp)
target_link_libraries(ffrig-logger PRIVATE ffrig_logger_node CLI11::CLI11 ffrig_warnings)
