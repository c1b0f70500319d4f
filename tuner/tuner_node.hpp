// ffrig-tuner's node: theta^{j+1} from task data with the instrument of [tuning] method, pairing
// tasks as the in-process engine does. --watch: from each task file the logger announces
// (confined to the session folder, checksum and authentication checked); --live: from the
// servo samples on the bus; offline: from files. A task that cannot be used is refused on
// FFRIG_TUNER_REFUSAL with the reason; no theta is broadcast for it.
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

#include <ostream>

namespace ffrig::rig {

class TunerNode {
 public:
  /// Subscribes to FFRIG_TASK_FILE (`live` false) or to the task channels (`live`).
  /// `folder`: --watch reads task files only inside it (confinement_folder of [logger] dir).
  /// `once`: run() ends after the first update or refusal.
  TunerNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat, bool live, bool once,
            const AuthSettings& auth, std::string folder = "");
  /// The rig's way (bus.hpp): --watch needs the control bus only; --live takes the servo
  /// samples from their own port and from the control bus (where lcm-logplayer replays a file).
  TunerNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat, bool live, bool once,
            const AuthSettings& auth, std::string folder = "");
  ~TunerNode();
  TunerNode(const TunerNode&) = delete;
  TunerNode& operator=(const TunerNode&) = delete;

  /// One update of a simulated task of the config's loop, dropped (when the config has a true
  /// plant): the first real task's update then costs what every later one does. Before the
  /// heartbeat says the tuner is there, so that no message waits for it.
  void warm_up();
  /// Runs until a signal (or, with `once`, the first update or refusal). The exit code: 0 for
  /// a daemon stopped by a signal; with `once` 0 for an update, 1 for a refusal.
  int run();
  /// The update from logged task files (m2: the two of a pair), printed as JSON; 0, or 1 after
  /// naming the problem.
  int offline(const std::vector<std::string>& paths);
  /// Every update printed is also written to `out` (one JSON line each, flushed), or nowhere
  /// when nullptr. `out` must outlive the node's run.
  void also_write_updates_to(std::ostream* out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffrig::rig
