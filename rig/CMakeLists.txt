# ffrig_rig: what the four processes share: the process sections of the config file, the LCM
# glue (channels, URLs, the bus, clocks, heartbeat, shutdown, FNV-1a), message <-> core
# conversions and the strict task log reader. The processes themselves are thin programs over it.
add_library(ffrig_rig
  src/auth.cpp
  src/bound_filter.cpp
  src/bus.cpp
  src/bus_url.cpp
  src/direct_channel.cpp
  src/mimo_rig.cpp
  src/clocks.cpp
  src/channel_bounds.cpp
  src/channels.cpp
  src/confined_file.cpp
  src/fnv1a.cpp
  src/fnv1a_thread.cpp
  src/guarded_main.cpp
  src/heartbeat.cpp
  src/key_lookup.cpp
  src/kill_point.cpp
  src/message_bounds.cpp
  src/ready_file.cpp
  src/realtime.cpp
  src/messages.cpp
  src/priority.cpp
  src/process_keys.cpp
  src/settings.cpp
  src/shutdown.cpp
  src/task_log.cpp
  src/task_file_reader.cpp
  src/theta_text.cpp
  src/repair.cpp
)
ffrig_public_headers(ffrig_rig)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
target_link_libraries(ffrig_rig
  PUBLIC ffrig_core ffrig_config ffrig_engine ffrig_lcmtypes nlohmann_json::nlohmann_json Threads::Threads
  PkgConfig::SODIUM
  PRIVATE tomlplusplus::tomlplusplus ffrig_warnings)

# The bare LCM round trip the rig's loop is measured against (scripts/bench_rig.sh).
add_executable(ffrig-lcm-pingpong bench/lcm_pingpong.cpp)
target_link_libraries(ffrig-lcm-pingpong PRIVATE ffrig_rig ffrig_warnings)
