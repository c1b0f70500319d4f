// One task over the bus: the core's FeedbackFeedforwardController computes u(k), the loop sends it
// on FFRIG_PLANT_U, waits for y(k) on FFRIG_PLANT_Y (sending u(k) again while it is missing, on
// the lockstep or the realtime clock), closes the sample and hands it to the servo blocks and the
// kept task. Everything the loop touches is allocated in the constructor: in steady state it
// allocates nothing and takes no lock (alloc_counter.hpp counts it; the task end reports it).
#pragma once

#include <lcm/lcm.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/stage_output_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "controller_ports.hpp"
#include "ffrig/controller.hpp"
#include "ffrig/mimo_axis_controller.hpp"
#include "ffrig/rig/kill_point.hpp"
#include "kept_task.hpp"
#include "servo_blocks.hpp"

namespace ffrig::rig {

/// What a task gave: its task end and the figures task_end_t does not carry.
struct TaskResult {
  ffrig_lcm::task_end_t end{};
  std::int64_t last_sample_ns = 0;
  double latency_p999_us = -1.0;  // not in task_end_t: the summary's and the benchmark's
  double behind_max_us = 0.0;     // realtime: the latest y(k) after its deadline
};

class TaskLoop {
 public:
  /// `kept` receives each task's start and samples (its samples vector is sized here).
  TaskLoop(ControllerPorts ports, const AuthSettings& auth, ServoBlocks& blocks, KeptTask& kept);

  /// LCM handler of FFRIG_PLANT_Y: never throws, never allocates.
  void on_output(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  /// LCM handler of FFRIG_STAGE_Y (a multi-axis rig): this axis's entry, if the message has one,
  /// taken as on_output takes y(k); a message for another number of axes is refused and named.
  /// Never throws, never allocates.
  void on_stage_output(const lcm_recv_buf_t* rb, const char* channel) noexcept;

  /// Before the first task: LCM (GLib) allocates an instance's locks on its first publish and
  /// its first dispatch: here, not in the first task.
  void warm_up();
  /// Runs task `task` with `theta`; `theta_latency_us` goes into its task start.
  TaskResult run(std::int64_t task, const Eigen::VectorXd& theta, std::int64_t theta_latency_us);

  /// True while a task runs (the handlers of the control channels only keep or drop then).
  bool in_task() const noexcept { return in_task_; }
  /// The task running or run last.
  std::int64_t task() const noexcept { return task_; }
  std::size_t samples() const noexcept { return reference_.size(); }

  /// A multi-axis controller on the realtime clock waits for y(k) on its CPU for up to `ns`
  /// after sending u(k) (yielding it between zero-timeout looks at its sockets) before it sleeps
  /// in ppoll; 0: it sleeps at once. Set by the constructor: kAnswerSpinNs at SCHED_FIFO, else
  /// 0 (tests set it to run the path without a realtime priority). The data do not depend on it.
  void spin_for_answers(std::int64_t ns) noexcept { answer_spin_ns_ = ns; }
  /// Answers of the last task taken while waiting on the CPU (spin_for_answers).
  std::int64_t answers_while_spinning() const noexcept { return answers_spun_; }

 private:
  void send_input(std::int64_t k, double u, bool resend);
  /// The answer to u(k) of (task, k): y(k) and the plant's stamp of its step.
  void take_answer(std::int64_t task, std::int64_t k, double y, std::int64_t utime) noexcept;

  ControllerPorts ports_;
  lcm::LCM& u_bus_;  // FFRIG_PLANT_U goes out here
  Signer u_signer_;  // a sender of its own, as ServoBlocks
  ServoBlocks& blocks_;
  KeptTask& kept_;
  std::vector<double> reference_;
  FeedbackFeedforwardController controller_;
  // A multi-axis rig: row `ports.axis->axis` of the loop runs instead of controller_ (the code
  // MimoLoop runs in-process, so the rig's u is the engine's bit for bit).
  std::optional<MimoAxisController> axis_;
  std::int64_t Ts_ns_;
  std::int64_t answer_spin_ns_ = 0;  // spin_for_answers
  std::int64_t answers_spun_ = 0;

  ffrig_lcm::plant_input_t input_{};
  ffrig_lcm::plant_output_t output_{};
  ffrig_lcm::stage_output_t stage_{};
  std::int64_t stage_refused_ = 0;  // FFRIG_STAGE_Y messages of another stage's shape
  ffrig_lcm::servo_sample_t servo_{};
  std::array<std::uint8_t, 256 + kTrailerBytes> input_buffer_{};
  bool in_task_ = false;
  std::int64_t task_ = -1, k_ = 0;
  bool got_y_ = false;
  double y_ = 0.0;
  std::int64_t y_ns_ = 0;
  std::int64_t y_utime_ = 0;  // the plant's stamp of y(k) [us, CLOCK_REALTIME]
  std::int64_t stale_y_ = 0;
  std::vector<std::int64_t> latency_ns_;  // u->y of every answered sample, late ones too
  std::vector<std::int64_t> sent_ns_;     // when u(k) was sent, per k
  std::vector<char> answered_;            // y(k) seen, per k (a resend's answer counts once)
  std::int64_t latency_count_ = 0;
  KillPoint kill_point_{"ffrig-controller"};  // test-only (kill_point.hpp)
};

}  // namespace ffrig::rig
