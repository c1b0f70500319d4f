// What the unit tests of the controller's parts share: a config (the paper's setup, short) and
// the ports a part talks through, all on one memq:// instance (no network, one thread).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <string>

#include "../node_unit/memq_bus.hpp"
#include "controller_ports.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::rig::test {

inline LoadedConfig part_config(const std::string& controller_lines = "wait_for = []\n",
                                std::int64_t samples = 200) {
  LoadedConfig c;
  c.path = "part-test.toml";
  c.rig = paper_setup();
  c.rig.samples = samples;
  c.rig.tasks = 2;
  c.process = parse_process_settings("[controller]\n" + controller_lines, c.path);
  return c;
}

/// The config, bus, heartbeat, signer and verifier a part of the controller is lent.
struct PartPorts {
  explicit PartPorts(const LoadedConfig& c)
      : config(c),
        auth(test_auth()),
        bus(lcm, ""),
        heartbeat("memq://", "controller", 10.0, auth),
        signer(auth),
        verifier(auth, "ffrig-controller", &heartbeat, config.process.lcm.bounds) {}
  ControllerPorts ports() { return {config, bus, lcm, heartbeat, signer, verifier}; }

  lcm::LCM lcm{"memq://"};
  LoadedConfig config;
  AuthSettings auth;
  RigBus bus;
  Heartbeat heartbeat;
  Signer signer;
  Verifier verifier;
};

}  // namespace ffrig::rig::test
