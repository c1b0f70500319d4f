// ffrig-tuner --watch for a multi-axis stage (issue 26): the axes' task files of one task are
// one task of the session. Each axis's logger announces its file on its axis's bus
// (axis_bus_url); once every axis's file of task j is in (read as the one-axis tuner reads one:
// confined to that axis's folder, checksum and authentication checked, bounded), the tuner runs
// estimate_mimo_update (core, the code ffrig-session runs) on the stacked data, pairing tasks
// for m2 as the engine does, and sends the stacked update (theta^{j+1} of every entry, its whole
// covariance) on every axis's bus: each axis's controller tests it against the stop rule as
// ffrig-session does and applies its row (its entries' parameters) if its guard passes them. A task
// any axis cannot give is refused on every axis's bus, naming the axis and the reason. A task file
// announced again gets its axis's answer again.
// --live: each axis's task is assembled from the servo samples on its bus instead (LiveTasks, as
// the one-axis --live does), and once every axis's task j is in, the same update goes out.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

/// One axis's end of the tuner: its bus, heartbeat, the one-axis view of its config (what its
/// task files hold: N, the row's parameters) and the folder its logger writes in.
struct TunerAxisBus {
  RigBus* bus;
  Heartbeat* heartbeat;
  const RigConfig* rig;
  std::string folder;
};

class MimoTunerNode {
 public:
  /// `live`: each axis's tasks assembled from the servo samples on its bus (live_tasks.hpp)
  /// instead of read from its logger's task files.
  MimoTunerNode(const LoadedConfig& config, MimoLoopModel model, EstimatorConfig estimator,
                std::vector<TunerAxisBus> axes, const AuthSettings& auth, bool live = false);
  ~MimoTunerNode();
  MimoTunerNode(const MimoTunerNode&) = delete;
  MimoTunerNode& operator=(const MimoTunerNode&) = delete;

  /// Serves every axis's task files until a shutdown signal; 0, or 3 if LCM failed.
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffrig::rig
