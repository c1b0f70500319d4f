// The controller process's session: task after task, the core's FeedbackFeedforwardController
// runs the loop over the bus (lockstep or realtime), theta changes only between tasks and only
// if the update passes the checks. The node wires its parts together and runs the session's
// order; each part is a type of its own (docs/_incoming/ctrl.md, "How the controller is built"):
//   PeerWatch      the other processes' heartbeats (waiting for them)
//   TaskLoop       one task: u(k) out, y(k) in, servo samples out (allocation-free)
//   ServoBlocks    the servo samples in blocks of 64 on FFRIG_SERVO_BLK
//   MidTaskInbox   thetas and refusals, kept raw while a task runs
//   TaskRepair     the logger's repairs and the task end sent again
//   ThetaIntake    the theta and every decision about a new one
//   SessionSummary the summary file (controller.json), written in one place
#pragma once

#include <lcm/lcm.h>

#include <memory>
#include <string>

#include "controller_ports.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/session.hpp"
#include "kept_task.hpp"
#include "mid_task_inbox.hpp"
#include "peer_watch.hpp"
#include "servo_blocks.hpp"
#include "session_summary.hpp"
#include "task_loop.hpp"
#include "task_repair.hpp"
#include "theta_intake.hpp"

namespace lcm {
class LCM;
}  // namespace lcm

namespace ffrig::rig {

class ControllerNode {
 public:
  /// @throws ConfigError for an invalid config.
  /// Every channel on `lcm` (e.g. memq://).
  ControllerNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat,
                 const AuthSettings& auth);
  /// The rig's way: u, y and the servo samples each on a port of their own (bus.hpp).
  /// `axis`: a multi-axis rig's axis this controller runs (nullptr: a one-axis stage); it
  /// must outlive the node.
  ControllerNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat,
                 const AuthSettings& auth, const MimoAxisSetup* axis = nullptr);

  /// Waits for the configured processes, runs the session, writes the summary.
  /// @return 0 after a full session, 3 if a process never showed up, 4 if the session stopped
  ///         early (no-theta policy stop, or a signal).
  int run();

 private:
  ControllerNode(const LoadedConfig& config, std::unique_ptr<RigBus> own_bus, RigBus* bus,
                 Heartbeat& heartbeat, const AuthSettings& auth, const MimoAxisSetup* axis);

  /// A summary of an unfinished session at [controller] summary: continue it (next task id,
  /// the theta after its last task). Returns the first task id to run.
  std::int64_t resume_session();
  /// The summary as it stands, with the next task id (written before each task start so that
  /// a restarted controller never reuses an id).
  void write_progress(std::int64_t next_task);
  void write_summary(bool complete, bool finished);
  /// FFRIG_SESSION_END: the outcome the session report is built from (session_end_t).
  void publish_session_end(bool complete, const std::string& reason);

  LoadedConfig config_;
  std::unique_ptr<RigBus> own_bus_;  // the one-instance constructor's
  RigBus& bus_;
  Heartbeat& heartbeat_;
  // "ffrig-controller", or "ffrig-controller --axis NAME": what its refusals are headed by.
  std::string label_;
  Signer signer_;      // what the controller publishes on the control bus
  Verifier verifier_;  // everything it receives
  ControllerPorts ports_;
  UpdateScheduler scheduler_;
  SessionSummary summary_;
  KeptTask kept_;
  ServoBlocks blocks_;
  TaskLoop loop_;
  PeerWatch peers_;
  MidTaskInbox inbox_;
  TaskRepair repair_;
  ThetaIntake intake_;
};

}  // namespace ffrig::rig
