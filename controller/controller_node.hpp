// The controller process's session: task after task, the core's FeedbackFeedforwardController
// runs the loop over the bus (lockstep or realtime), theta changes only between tasks and only
// if the update passes the checks. Everything the loop touches is allocated in the constructor.
#pragma once

#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/controller.hpp"
#include "ffrig/rig/heartbeat.hpp"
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
  ControllerNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat);

  /// Waits for the configured processes, runs the session, writes the summary.
  /// @return 0 after a full session, 3 if a process never showed up, 4 if the session stopped
  ///         early (no-theta policy stop, or a signal).
  int run();

  // LCM handlers: never throw, never allocate while a task runs.
  void on_output(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_heartbeat(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_theta(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_refusal(const lcm_recv_buf_t* rb, const char* channel) noexcept;

 private:
  struct TaskResult {
    ffrig_lcm::task_end_t end;
    std::int64_t last_sample_ns = 0;
  };
  enum class AfterTask { kContinue, kStop, kConverged };

  bool wait_for_processes();
  TaskResult run_task(std::int64_t task);
  void send_input(std::int64_t k, double u, bool resend);
  AfterTask await_update(const UpdateScheduler::Due& due, std::int64_t last_sample_ns);
  AfterTask no_theta(const UpdateScheduler::Due& due, const std::string& why);
  /// "" if `m` answers `due` (task, pair, method, theta it ran with), else why not.
  std::string wrong_update(const ffrig_lcm::theta_update_t& m,
                           const UpdateScheduler::Due& due) const;
  void decide(std::int64_t from_task, std::int64_t for_task, bool accepted,
              const std::string& reason);
  void drain_during_task_messages();
  bool wait_for_plant(std::int64_t since_ns);
  void write_summary(bool complete) const;

  LoadedConfig config_;
  lcm::LCM& lcm_;
  Heartbeat& heartbeat_;
  std::vector<double> reference_;
  FeedbackFeedforwardController controller_;
  UpdateScheduler scheduler_;
  Eigen::VectorXd theta_;
  std::vector<std::string> names_;
  std::int64_t Ts_ns_;
  std::int64_t last_theta_latency_us_ = -1;
  std::int64_t converged_after_ = -1;  // [tuning] stop: task of the first insignificant update

  // Loop state, preallocated.
  std::string input_channel_, servo_channel_;
  ffrig_lcm::plant_input_t input_{};
  ffrig_lcm::plant_output_t output_{};
  ffrig_lcm::servo_sample_t servo_{};
  std::array<std::uint8_t, 128> input_buffer_{}, servo_buffer_{};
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
};

}  // namespace ffrig::rig
