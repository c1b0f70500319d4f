// The controller process's session: task after task, the core's FeedbackFeedforwardController
// runs the loop over the bus (lockstep or realtime), theta changes only between tasks and only
// if the update passes the checks. Everything the loop touches is allocated in the constructor.
#pragma once

#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <ffrig_lcm/repair_request_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "ffrig/controller.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/kill_point.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/session.hpp"

#include <lcm/lcm.h>

namespace lcm {
class LCM;
}  // namespace lcm

namespace ffrig::rig {

enum class TaskStatus : std::int8_t { kComplete = 0, kPlantSilent = 1, kShutdown = 2 };

class ControllerNode {
 public:
  /// @throws ConfigError for an invalid config.
  /// Every channel on `lcm` (e.g. memq://).
  ControllerNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat,
                 const AuthSettings& auth);
  /// The rig's way: u, y and the servo samples each on a port of their own (bus.hpp).
  ControllerNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat,
                 const AuthSettings& auth);

  /// Waits for the configured processes, runs the session, writes the summary.
  /// @return 0 after a full session, 3 if a process never showed up, 4 if the session stopped
  ///         early (no-theta policy stop, or a signal).
  int run();

  // LCM handlers: never throw, never allocate while a task runs.
  void on_output(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_heartbeat(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_theta(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_refusal(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  // Faults (task_repair.cpp): between tasks only; ignored while a task runs.
  void on_repair_request(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_task_file(const lcm_recv_buf_t* rb, const char* channel) noexcept;

 private:
  struct TaskResult {
    ffrig_lcm::task_end_t end{};
    std::int64_t last_sample_ns = 0;
    double latency_p999_us = -1.0;  // not in task_end_t: the summary's and the benchmark's
    double behind_max_us = 0.0;     // realtime: the latest y(k) after its deadline
  };
  enum class AfterTask { kContinue, kStop, kConverged };

  ControllerNode(const LoadedConfig& config, std::unique_ptr<RigBus> own_bus, RigBus* bus,
                 Heartbeat& heartbeat, const AuthSettings& auth);

  bool wait_for_processes();
  TaskResult run_task(std::int64_t task);
  void send_input(std::int64_t k, double u, bool resend);
  /// Appends a closed sample to the block being filled (no bus traffic).
  void add_to_block(const ffrig_lcm::servo_sample_t& s) noexcept { block_.samples[block_.n++] = s; }
  bool block_full() const noexcept { return block_.n == ffrig_lcm::servo_block_t::CAPACITY; }
  /// Sends the block of `task` on FFRIG_SERVO_BLK if it holds a sample (entries past n zeroed),
  /// then empties it. Allocation-free.
  void send_block(std::int64_t task) noexcept;
  AfterTask await_update(const UpdateScheduler::Due& due, std::int64_t last_sample_ns);
  AfterTask no_theta(const UpdateScheduler::Due& due, const std::string& why);
  /// [controller] frozen, after a task: every theta received so far is refused (theta stays).
  void refuse_thetas_while_frozen(std::int64_t task);
  /// "" if `m` answers `due` (task, pair, method, theta it ran with), else why not.
  std::string wrong_update(const ffrig_lcm::theta_update_t& m,
                           const UpdateScheduler::Due& due) const;
  void decide(std::int64_t from_task, std::int64_t for_task, bool accepted,
              const std::string& reason);
  void drain_during_task_messages();
  bool wait_for_plant(std::int64_t since_ns);
  void write_summary(bool complete) const;
  /// FFRIG_SESSION_END: the outcome the session report is built from (session_end_t).
  void publish_session_end(bool complete, const std::string& reason);

  // Faults and restarts (task_repair.cpp).
  /// After a task end: waits for the logger's announcement of the task file (if a logger is on
  /// the bus), sending the kept samples again that it asks for and the task end again if no
  /// announcement comes, up to [controller] task_file_timeout.
  void settle_task_file(const ffrig_lcm::task_end_t& end);
  /// Answers the repair requests received so far for the last task.
  void answer_repairs();
  /// In await_update: no theta for theta_reask_after: the task end goes out again, the logger
  /// announces the file again and the tuner answers again.
  void reask_theta(std::int64_t& next_reask_ns);
  /// True (after a note) for a theta of a task already decided: a repeated answer.
  bool repeated_theta(const ffrig_lcm::theta_update_t& m);
  /// A summary of an unfinished session at [controller] summary: continue it (next task id,
  /// the theta after its last task). Returns the first task id to run.
  std::int64_t resume_session();
  /// The summary as it stands, with the next task id (written before each task start so that
  /// a restarted controller never reuses an id).
  void write_progress(std::int64_t next_task);

  LoadedConfig config_;
  std::unique_ptr<RigBus> own_bus_;  // the one-instance constructor's
  RigBus& bus_;
  lcm::LCM& lcm_;        // the control channels
  lcm::LCM& u_bus_;      // FFRIG_PLANT_U goes out here
  lcm::LCM& servo_bus_;  // FFRIG_SERVO_BLK goes out here
  Heartbeat& heartbeat_;
  Signer signer_;  // what the controller publishes on the control bus
  // One sender per port (auth.hpp: sequence numbers per sender): a receiver of two ports sees
  // each sender's messages in order, whatever the order it handles the two sockets in.
  Signer u_signer_, servo_signer_;
  Verifier verifier_;  // everything it receives
  std::vector<double> reference_;
  FeedbackFeedforwardController controller_;
  UpdateScheduler scheduler_;
  Eigen::VectorXd theta_;
  // Covariance of theta_ (that of the update it came from; empty for theta_init): the stop rule
  // tests an update against its own covariance plus this (core/stop_rule.hpp).
  Eigen::MatrixXd theta_covariance_;
  std::vector<std::string> names_;
  std::int64_t Ts_ns_;
  std::int64_t last_theta_latency_us_ = -1;
  std::int64_t converged_after_ = -1;  // [tuning] stop: task of the first insignificant update

  // Loop state, preallocated.
  ffrig_lcm::plant_input_t input_{};
  ffrig_lcm::plant_output_t output_{};
  ffrig_lcm::servo_sample_t servo_{};
  std::array<std::uint8_t, 128 + kTrailerBytes> input_buffer_{};
  // The servo samples go out in blocks (servo_block_t): one message per 64 samples for the
  // logger to wake for instead of one per sample, sent after the next u(k) (off the round trip).
  ffrig_lcm::servo_block_t block_{};
  std::vector<std::uint8_t> block_buffer_;  // its encoding and trailer, sized once
  bool in_task_ = false;
  std::int64_t task_ = -1, k_ = 0;
  bool got_y_ = false;
  double y_ = 0.0;
  std::int64_t y_ns_ = 0;
  std::int64_t stale_y_ = 0;
  std::vector<std::int64_t> latency_ns_;  // u->y of every answered sample, late ones too
  std::vector<std::int64_t> sent_ns_;     // when u(k) was sent, per k
  std::vector<char> answered_;            // y(k) seen, per k (a resend's answer counts once)
  std::int64_t latency_count_ = 0;
  KillPoint kill_point_{"ffrig-controller"};  // test-only (kill_point.hpp)

  // Messages that arrive while a task runs are kept raw (one slot each) and judged after it.
  std::vector<std::uint8_t> theta_raw_, refusal_raw_;
  bool theta_raw_pending_ = false, refusal_raw_pending_ = false;
  std::int64_t raw_dropped_ = 0;
  std::vector<ffrig_lcm::theta_update_t> theta_inbox_;
  std::vector<ffrig_lcm::tuner_refusal_t> refusal_inbox_;
  std::int64_t arrived_during_task_ = -1;  // task that ran when the raw slot was filled

  // Last heartbeat seen [ns, monotonic] of plant, logger, tuner.
  std::array<std::int64_t, 3> seen_ns_{{0, 0, 0}};

  nlohmann::json summary_tasks_ = nlohmann::json::array();

  // Faults: the last task's start, end and servo samples, kept for repairs (preallocated).
  std::vector<ffrig_lcm::servo_sample_t> kept_;
  ffrig_lcm::task_start_t kept_start_{};
  ffrig_lcm::task_end_t kept_end_{};
  std::vector<ffrig_lcm::repair_request_t> repair_inbox_;
  std::int64_t task_file_seen_ = -1;  // last task the logger announced a file for
  bool task_file_complete_ = false;   // ... and whether it said complete
  std::set<std::pair<std::int64_t, std::uint64_t>> seen_thetas_;  // (task, FNV-1a) judged
  std::int64_t next_task_ = 0;                                    // for write_summary
  bool writing_progress_ = false;  // write_summary of an unfinished session
  std::int64_t repairs_sent_ = 0, ends_resent_ = 0, starts_resent_ = 0;
};

}  // namespace ffrig::rig
