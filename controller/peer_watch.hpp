// The controller's view of the other processes: the last heartbeat of the plant, the logger and
// the tuner, waiting for them at start-up ([controller] wait_for) and for the plant after it
// fell silent in a task.
#pragma once

#include <lcm/lcm.h>

#include <array>
#include <cstdint>

#include "controller_ports.hpp"

namespace ffrig::rig {

enum class Peer : std::size_t { kPlant = 0, kLogger = 1, kTuner = 2 };

class PeerWatch {
 public:
  explicit PeerWatch(ControllerPorts ports) : ports_(ports) {}

  /// LCM handler of FFRIG_HEARTBEAT_*: never throws, never allocates.
  void on_heartbeat(const lcm_recv_buf_t* rb, const char* channel) noexcept;

  /// [ns, monotonic] of the last heartbeat of `p`; 0 if none came yet.
  std::int64_t seen_ns(Peer p) const { return seen_ns_[static_cast<std::size_t>(p)]; }

  /// Until every process of [controller] wait_for has sent a heartbeat: false (after naming the
  /// missing ones) at [controller] startup_timeout or on a shutdown signal.
  bool wait_for_processes();
  /// Until the plant sends a heartbeat newer than `since_ns`; false on a shutdown signal.
  bool wait_for_plant(std::int64_t since_ns);

 private:
  ControllerPorts ports_;
  std::array<std::int64_t, 3> seen_ns_{{0, 0, 0}};  // by Peer
};

}  // namespace ffrig::rig
