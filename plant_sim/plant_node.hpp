// ffrig-plant's node: answers each u(k) on FFRIG_PLANT_U with y(k) on FFRIG_PLANT_Y, stepping the
// core's PlantEmulator (true system and noise from the config). A new task id restarts the
// plant from rest with the noise stream of (seed, realization, task). Each (task, k) steps the
// plant exactly once and in order: a repeat of the last u is answered again without stepping
// (repeated = 1); an old u, one ahead of the plant, or a task that does not start at k = 0 is
// counted and not answered. Allocation-free per message.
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

class PlantNode {
 public:
  /// Subscribes to FFRIG_PLANT_U on `lcm`; answers on the same instance.
  /// @throws ConfigError for an invalid plant config.
  PlantNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat,
            const AuthSettings& auth);
  /// The rig's way: u received on its own port (bus.of(FFRIG_PLANT_U)), y published on its own
  /// (bus.sender(FFRIG_PLANT_Y), bus.hpp: the plant never receives its own y).
  PlantNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat,
            const AuthSettings& auth);
  ~PlantNode();
  PlantNode(const PlantNode&) = delete;
  PlantNode& operator=(const PlantNode&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ffrig::rig
