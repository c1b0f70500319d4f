// A tuning session in-process: task after task, the controller and plant objects run the loop,
// the estimator computes theta^{j+1}, the update limits decide whether it is applied. The
// distributed rig runs the same pieces in separate processes and must give the same numbers.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "ffrig/batched_estimator.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/controller.hpp"
#include "ffrig/error_stats.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/stop_rule.hpp"
#include "ffrig/superposed_loop.hpp"
#include "ffrig/update_limits.hpp"

namespace ffrig {

/// Decides after which task an update is due and from which tasks: every task for the
/// one-task instruments; for `m2` each pair of consecutive tasks run with the same theta.
class UpdateScheduler {
 public:
  struct Due {
    std::int64_t first;
    std::int64_t second;  ///< -1 unless m2
  };
  explicit UpdateScheduler(Method method) : method_(method) {}
  /// A usable task finished with theta; returns the tasks to estimate from, if due now.
  std::optional<Due> task_finished(std::int64_t task, const Eigen::VectorXd& theta);
  /// Forget a pending first task (e.g. after an unusable task).
  void reset() { pending_.reset(); }

 private:
  Method method_;
  std::optional<std::pair<std::int64_t, Eigen::VectorXd>> pending_;
};

struct TaskOutcome {
  std::int64_t task = 0;
  Eigen::VectorXd theta;    ///< theta the task ran with
  ErrorStats error;         ///< of e_m over the task [m]
  bool update_due = false;  ///< an update was computed (or attempted) after this task
  std::optional<Update> update;
  std::string estimator_error;  ///< why no update could be computed ("" if none)
  UpdateDecision decision;      ///< the controller's verdict on update->theta_next
  Eigen::VectorXd theta_after;  ///< theta for the next task
  /// The stop rule's Wald test of the update (absent without an update).
  std::optional<WaldTest> wald;
  /// This task's update was the session's first statistically insignificant one: tuning
  /// converged after this task.
  bool converged = false;
  /// The session ends after this task (stop = "end" once converged).
  bool session_ends = false;
  /// stop = "keep" / "end": the update was not applied because tuning had converged.
  bool theta_kept = false;
};

class InProcessSession {
 public:
  /// @throws ConfigError for an invalid config.
  explicit InProcessSession(const RigConfig& config, std::uint64_t realization = 0);

  /// Runs the next task with the current theta, then the update if one is due.
  TaskOutcome run_next_task();
  /// run_next_task() of several distinct sessions, their closed loops interleaved sample by
  /// sample (run_tasks): each session's outcome is bit for bit what run_next_task() gives it.
  /// outcomes[i] belongs to sessions[i]; at most kMaxInterleaved sessions per call.
  static constexpr std::size_t kMaxInterleaved = 64;
  static void run_next_tasks(InProcessSession* const* sessions, std::size_t count,
                             TaskOutcome* outcomes);
  /// The same with the task data from a SuperposedLoop built from this session's config
  /// instead of the loop objects: unforced[i] is the unforced error of session i's next task
  /// (SuperposedLoop::unforced_error of its realization and task). For Monte Carlo engines:
  /// the numbers equal the loop's up to rounding, at a fraction of the cost. The updates of
  /// sessions with the same model and estimator are computed together (one batch).
  static void run_next_tasks(InProcessSession* const* sessions, std::size_t count,
                             const SuperposedLoop& loop, const std::vector<double>* const* unforced,
                             TaskOutcome* outcomes);
  /// The id of the task run_next_task() runs next.
  std::int64_t next_task() const { return next_task_; }
  /// Starts the session over as if newly constructed for `realization`: theta = theta_init,
  /// task 0 next, nothing pending. Cheaper than a new session (no validation, no set-up), for
  /// Monte Carlo engines that run many realizations with one session.
  void restart(std::uint64_t realization);
  std::uint64_t realization() const { return realization_; }
  /// The task after which the stop rule found tuning converged (-1: not yet).
  std::int64_t converged_after() const { return converged_after_; }
  /// stop = "end" and converged: the session is over (run_next_task still runs tasks, with
  /// theta kept, for engines that run a fixed count).
  bool finished() const { return converged_after_ >= 0 && config_.stop.policy == StopPolicy::kEnd; }
  const Eigen::VectorXd& theta() const { return theta_; }
  /// Data of the task run last.
  const TaskData& last_task() const { return tasks_[last_]; }
  const LoopModel& model() const { return model_; }

 private:
  // run_next_task() in three parts: pick the buffer and describe the task, run the loop, then
  // the statistics and the update.
  // r_from: the id of the superposed loop whose reference the buffer's r held (r_from_), which
  // is forgotten: whoever fills the buffer now records it again.
  TaskData& begin_next_task(TaskOutcome& out, int& previous, std::uint64_t& r_from);
  // finish for several sessions at once; the updates of sessions that estimate alike are
  // computed as one batch.
  // shared_r: the superposed loop's reference, which the buffers the loop filled hold
  // (UpdateRequest::shared_r); nullptr for the loop objects.
  static void finish_tasks(InProcessSession* const* sessions, std::size_t count,
                           TaskOutcome* outcomes, const int* previous,
                           const std::vector<double>* shared_r = nullptr,
                           std::uint64_t shared_r_loop = 0);
  // The update's verdict and theta for the next task, once the update (or its error) is known.
  void apply_update(TaskOutcome& out, std::optional<Update> update, const std::string& error);

  RigConfig config_;
  LoopModel model_;
  std::uint64_t realization_;
  FeedbackFeedforwardController controller_;
  PlantEmulator plant_;
  UpdateScheduler scheduler_;
  Eigen::VectorXd theta_;
  /// Covariance of theta_ as an estimate (the update that produced it); empty for theta_init.
  /// The stop rule tests theta^Delta against the update's covariance plus this (stop_rule.hpp).
  Eigen::MatrixXd theta_covariance_;
  std::int64_t next_task_ = 0;
  std::int64_t converged_after_ = -1;
  TaskData tasks_[2];  // the last two tasks for m2 (it needs the previous one); else [0] only
  // Per buffer, what the superposed loop's fill learnt of it (unset for the loop objects), and
  // the id of the loop whose reference its r holds (0: none known).
  std::optional<SuperposedLoop::Filled> filled_[2];
  std::uint64_t r_from_[2] = {0, 0};
  EstimatorCache cache_;  // reference-only instruments, kept across tasks
  // Model and estimator settings as numbers: sessions with equal keys can share a batch.
  std::vector<double> estimation_key_;
  int last_ = 1;
};

}  // namespace ffrig
