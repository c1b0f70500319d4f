// ffrig-logger's node: records the rig's channels (rig/channels.hpp) into standard LCM log files,
// one per task and session.lcmlog (the control traffic), rewrites index.json after each task and
// announces the file on FFRIG_TASK_FILE; repairs missing samples, resumes a session folder,
// reports failed writes (logger_node.cpp's header says how).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

class LoggerNode {
 public:
  /// Creates (or resumes) the session folder `dir` and subscribes to the rig's channels.
  /// @throws IoError if the folder or its files cannot be written, ProtocolError if its index
  ///         cannot be resumed.
  LoggerNode(const LoadedConfig& config, const std::string& dir, lcm::LCM& lcm,
             Heartbeat& heartbeat, const AuthSettings& auth);
  /// The rig's way: the servo samples from their own port (bus.of(FFRIG_SERVO_BLK), bus.hpp), the
  /// rest from the control bus; u and y are not received (each servo sample holds them).
  LoggerNode(const LoadedConfig& config, const std::string& dir, RigBus& bus, Heartbeat& heartbeat,
             const AuthSettings& auth);
  ~LoggerNode();
  LoggerNode(const LoggerNode&) = delete;
  LoggerNode& operator=(const LoggerNode&) = delete;

  /// The session folder (absolute).
  const std::string& dir() const;
  std::size_t tasks_in_index() const;
  /// Timers: repeat a repair request, close a task whose repair deadline passed.
  void tick() noexcept;
  /// Closes an open task file as incomplete (`why`) and the session log.
  void close(const std::string& why);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string dir_;
};

}  // namespace ffrig::rig
