// ffrig-plant's node for a multi-axis stage (issue 26): one coupled MimoPlant (core, the physics
// MimoLoop runs in-process) answering every axis's controller. The u's come on each axis's bus
// (axis_bus_url). The plant steps (task, k) once, when u(k) of every axis has come, and then
// answers every axis at once: one stage_output_t on FFRIG_STAGE_Y (axis 0's bus, read by every
// axis's controller), each axis's y(k) an entry of it: one signed send a step instead of one per
// axis (docs/performance.md). The axes run in lockstep with each other whatever the clock.
// Per axis as ffrig-plant does for one: a new task id restarts the plant from rest with the noise
// streams of (seed, realization, task) (every axis must start it at k = 0; an older task's u(0)
// restarts it only once the current task has run to its end); a repeat of u(k) after the step
// is answered again without stepping (repeated = 1, in a message with that axis's entry only,
// so that no other axis takes it); an old u, one ahead of the plant, or a task that did not
// start at k = 0 is counted and not answered. Each axis's bus has its own verifier
// (authentication, bounds); the answers have one signer (the rig has one key). Allocation-free
// per message.
// The fault points of the one-axis plant ([plant_sim] lose_u_at, stall_at, lose_y_at in the tasks
// of fault_tasks, plant_faults.hpp) act per axis, on the axes of fault_axes (every axis if empty):
// a first u(k) of such an axis lost, its first answer delayed (the plant's thread sleeps: the
// answer of every axis waits), its first y(k) lost (its entry left out of the step's answer);
// each injected fault is named on stderr (axis, task, k) so that a test can check it happened
// where it was asked for.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ffrig/mimo_plant.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

/// One axis's end of the plant: its bus and heartbeat (owned by the program).
struct PlantAxisBus {
  std::string name;  ///< the axis's name (messages)
  RigBus* bus;
  Heartbeat* heartbeat;
};

class MimoPlantNode {
 public:
  /// Subscribes to FFRIG_PLANT_U on every axis's bus (its own port); every axis's y goes out in
  /// one FFRIG_STAGE_Y on axis 0's bus (axes.front()). `samples` is N of a task (after the last
  /// the plant is idle); `plant_sim` gives the noise realization and the fault points.
  /// @throws ConfigError for a fault_axes entry that names no axis, or more axes than
  /// stage_output_t carries (MAX_AXES).
  MimoPlantNode(MimoPlant plant, std::vector<PlantAxisBus> axes, const PlantSimSettings& plant_sim,
                std::int64_t samples, const AuthSettings& auth, const LcmSettings& lcm);
  ~MimoPlantNode();
  MimoPlantNode(const MimoPlantNode&) = delete;
  MimoPlantNode& operator=(const MimoPlantNode&) = delete;

  /// Serves every axis's u until a shutdown signal; false if LCM failed.
  bool serve_until_shutdown();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffrig::rig
