# ffrig-session: a tuning session run in-process (the same objects the distributed rig runs).
add_executable(ffrig-session ffrig_session.cpp)
target_link_libraries(ffrig-session PRIVATE ffrig_config CLI11::CLI11 ffrig_warnings)
