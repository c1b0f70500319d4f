// ffrig-tuner --watch for a multi-axis stage (issue 26): the axes' task files of one task are
// one task of the session. Each axis's logger announces its file on its axis's bus
// (axis_bus_url); once every axis's file of task j is in (read as the one-axis tuner reads one:
// confined to that axis's folder, checksum and authentication checked, bounded), the tuner runs
// estimate_mimo_update (core, the code ffrig-session runs) on the stacked data, pairing tasks
// for m2 as the engine does, and sends each axis its row of theta^{j+1} (its entries' parameters,
// their covariance block) on its bus. A task any axis cannot give is refused on every axis's bus,
// naming the axis and the reason. A task file announced again gets its axis's answer again.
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
  MimoTunerNode(const LoadedConfig& config, MimoLoopModel model, EstimatorConfig estimator,
                std::vector<TunerAxisBus> axes, const AuthSettings& auth);
  ~MimoTunerNode();
  MimoTunerNode(const MimoTunerNode&) = delete;
  MimoTunerNode& operator=(const MimoTunerNode&) = delete;

  /// Serves every axis's task files until a shutdown signal; 0, or 3 if LCM failed.
  int run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The update of row `axis` alone: theta, delta, std, intervals and the covariance block at
/// `rows`; the rest (method, tasks, N, condition, warnings) as the stacked update's.
Update row_update(const Update& stacked, const std::vector<Eigen::Index>& rows);

}  // namespace ffrig::rig
