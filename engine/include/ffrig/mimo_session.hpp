// A tuning session of a multi-axis stage in-process (issue 26): task after task, MimoLoop runs
// one task of every axis at once, estimate_mimo_update computes every theta from it, each axis's
// guard (mimo_guard.hpp) decides on the entries that feed its drive, and the stop rule tests the
// whole update. The rig runs the same pieces in its processes (a controller per axis).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/error_stats.hpp"
#include "ffrig/mimo_estimator.hpp"
#include "ffrig/mimo_loop.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/session.hpp"
#include "ffrig/stop_rule.hpp"
#include "ffrig/update_limits.hpp"

namespace ffrig {

struct MimoTaskOutcome {
  std::int64_t task = 0;
  Eigen::VectorXd theta;          ///< the stacked theta the task ran with
  std::vector<ErrorStats> error;  ///< of e_a over the task, per axis [m]
  bool update_due = false;        ///< an update was computed (or attempted) after this task
  std::optional<MimoUpdate> update;
  std::string estimator_error;  ///< why no update could be computed ("" if none)
  /// Per axis: its guard's verdict on the entries that feed its drive.
  std::vector<UpdateDecision> decisions;
  Eigen::VectorXd theta_after;   ///< theta for the next task
  std::optional<WaldTest> wald;  ///< the stop rule's test of the whole update
  bool converged = false;        ///< the session's first insignificant update
  bool session_ends = false;     ///< stop = "end" once converged
  bool theta_kept = false;       ///< stop = "keep" / "end": not applied, tuning had converged
  /// Every axis accepted the update.
  bool applied() const;
};

class MimoSession {
 public:
  /// @throws ConfigError for a config without [[axes]], an instrument not defined for several
  ///         axes, or a stage the loop cannot run.
  explicit MimoSession(const RigConfig& config, std::uint64_t realization = 0);

  /// Runs the next task with the current theta, then the update if one is due.
  MimoTaskOutcome run_next_task();
  std::int64_t next_task() const { return next_task_; }
  std::int64_t converged_after() const { return converged_after_; }
  bool finished() const { return converged_after_ >= 0 && config_.stop.policy == StopPolicy::kEnd; }
  const Eigen::VectorXd& theta() const { return theta_; }
  const MimoLoopModel& model() const { return model_; }
  const RigConfig& config() const { return config_; }
  /// Every parameter's name, "<function>[<drive>,<reference>]", in theta's order.
  const std::vector<std::string>& names() const { return names_; }
  /// theta0 of the tuned entries (empty when the file gives none: a custom stage).
  const Eigen::VectorXd& theta0() const { return theta0_; }
  /// Data of the task run last.
  const MimoTaskData& last_task() const { return tasks_[last_]; }

 private:
  void apply_update(MimoTaskOutcome& out, MimoUpdate update);

  RigConfig config_;
  MimoLoopModel model_;
  EstimatorConfig estimator_;
  UpdateLimits limits_;
  std::vector<std::string> names_;
  Eigen::VectorXd theta0_;
  std::uint64_t realization_;
  MimoLoop loop_;
  UpdateScheduler scheduler_;
  Eigen::VectorXd theta_;
  Eigen::MatrixXd theta_covariance_;  // of theta_ as an estimate; empty for theta_init
  std::int64_t next_task_ = 0;
  std::int64_t converged_after_ = -1;
  MimoTaskData tasks_[2];  // the last two tasks for m2; else [0] only
  int last_ = 1;
};

}  // namespace ffrig
