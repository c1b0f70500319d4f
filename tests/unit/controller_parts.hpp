// What the unit tests of the controller's parts share: a config (the paper's setup, short) and
// the ports a part talks through, all on one memq:// instance (no network, one thread).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <string>

#include "../node_unit/memq_bus.hpp"
#include "../rig_unit/example_theta_update.hpp"
#include "controller_ports.hpp"
#include "ffrig/rig_config.hpp"
#include "kept_task.hpp"
#include "mid_task_inbox.hpp"
#include "peer_watch.hpp"
#include "servo_blocks.hpp"
#include "session_summary.hpp"
#include "task_loop.hpp"
#include "task_repair.hpp"
#include "theta_intake.hpp"

namespace ffrig::rig::test {

inline LoadedConfig part_config(const std::string& controller_lines = "wait_for = []\n",
                                std::int64_t samples = 2000) {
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

/// Every part of the controller, wired as ControllerNode wires them, nothing subscribed: a test
/// subscribes the handlers of the parts it tests.
struct PartRig : PartPorts {
  explicit PartRig(const LoadedConfig& c)
      : PartPorts(c),
        blocks(bus, auth),
        loop(ports(), auth, blocks, kept),
        peers(ports()),
        inbox(ports(), loop),
        repair(ports(), blocks, kept, loop, peers),
        intake(ports(), inbox, repair, summary) {}
  /// The inbox on FFRIG_THETA and FFRIG_TUNER_REFUSAL, as ControllerNode subscribes it.
  void subscribe_inbox() {
    subscribe_c<MidTaskInbox, &MidTaskInbox::on_theta>(lcm, channel::kTheta, &inbox, 1000);
    subscribe_c<MidTaskInbox, &MidTaskInbox::on_refusal>(lcm, channel::kTunerRefusal, &inbox, 1000);
  }
  KeptTask kept;
  ServoBlocks blocks;
  TaskLoop loop;
  PeerWatch peers;
  MidTaskInbox inbox;
  TaskRepair repair;
  SessionSummary summary;
  ThetaIntake intake;
};

}  // namespace ffrig::rig::test
