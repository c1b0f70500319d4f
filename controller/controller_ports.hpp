// What every part of the controller talks through, owned by ControllerNode and lent to each part:
// the config, the bus, the heartbeat, the control bus's signer and the one verifier of everything
// the controller receives (one, so that each sender's sequence numbers are checked once).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/mimo_axis.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

struct ControllerPorts {
  const LoadedConfig& config;
  RigBus& bus;
  lcm::LCM& control;  // the control channels (task start and end, theta, decisions)
  Heartbeat& heartbeat;
  Signer& signer;  // what the controller publishes on the control bus
  Verifier& verifier;
  /// A multi-axis rig: the axis this controller runs (row `axis` of the loop); nullptr for a
  /// one-axis stage (today's controller).
  const MimoAxisSetup* axis = nullptr;
};

}  // namespace ffrig::rig
