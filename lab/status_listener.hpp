// ffrig-status's listener on the rig's bus (it publishes nothing): heartbeats per process,
// message counts per channel, and per task what the bus said (start, end, update, decision,
// refusal, task file). The program (ffrig_status.cpp) is a thin adapter: options, bus, loop.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <memory>
#include <string>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::rig {

class StatusListener {
 public:
  /// Subscribes on `lcm`: with `follow`, to the task and control channels only (no plant
  /// traffic); else to every FFRIG_ channel. `as_json`: print JSON instead of text.
  /// `servo`: with `follow`, where the servo samples travel if not on `lcm` (their own port,
  /// bus.hpp); nullptr: on `lcm`. `bounds`: [lcm] max_*, each channel's bound (channel_bounds.hpp).
  StatusListener(lcm::LCM& lcm, const RigConfig& config, bool follow, bool as_json,
                 std::int64_t queue_capacity, const AuthSettings& auth, lcm::LCM* servo = nullptr,
                 const MessageBounds& bounds = {});
  ~StatusListener();
  StatusListener(const StatusListener&) = delete;
  StatusListener& operator=(const StatusListener&) = delete;

  /// The controller's heartbeat said the session is over: state_code SESSION_DONE,
  /// SESSION_STOPPED or FAILED (the code, never the text).
  bool session_over() const;
  /// Over, and not FAILED (the controller did run the session).
  bool session_ran() const;
  /// [ns, monotonic] when session_over() became true.
  std::int64_t session_over_ns() const;
  /// --follow: prints every task whose line is complete; `all` prints the rest too.
  void flush(bool all);
  /// The status report: processes, channel rates, the last task end and decision.
  void print_status(double listened_s, const std::string& url) const;
  /// How many of plant, controller, logger, tuner sent no heartbeat and are not finished.
  int missing_processes() const;
  /// `process` ran to its end and exited (the controller after its session): without a
  /// heartbeat it is shown as "finished: `what`", not as missing.
  void mark_finished(const std::string& process, const std::string& what);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffrig::rig
