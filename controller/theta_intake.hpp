// The theta the controller runs with and every decision about a new one: an update is applied
// only between tasks, only if it answers the task just run (task, pair, method, theta it ran
// with), passes the stop rule and the guard ([limits]); otherwise it is refused by name. The
// no-theta policies and the frozen evaluation decide what follows when none is applied. Each
// decision goes out on FFRIG_THETA_DECISION and into the session summary.
#pragma once

#include <ffrig_lcm/theta_update_t.hpp>

#include <Eigen/Dense>
#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "controller_ports.hpp"
#include "ffrig/session.hpp"
#include "mid_task_inbox.hpp"
#include "session_summary.hpp"
#include "task_repair.hpp"

namespace ffrig::rig {

/// What the session does after a task's decisions.
enum class AfterTask { kContinue, kStop, kConverged };

class ThetaIntake {
 public:
  ThetaIntake(ControllerPorts ports, MidTaskInbox& inbox, TaskRepair& repair,
              SessionSummary& summary);

  const Eigen::VectorXd& theta() const { return theta_; }
  /// A resumed session's theta (the one after its last task).
  void resume_with(const Eigen::VectorXd& theta) { theta_ = theta; }
  /// [us] last sample of a task -> its theta applied (-1 before any): the next task start's.
  std::int64_t theta_latency_us() const { return last_theta_latency_us_; }
  /// [tuning] stop: the task of the first insignificant update (-1: none).
  std::int64_t converged_after() const { return converged_after_; }

  /// Waits for the update `due` names and decides on each theta that comes (and on a refusal).
  AfterTask await_update(const UpdateScheduler::Due& due, std::int64_t last_sample_ns);
  /// [controller] frozen, after a task: every theta received so far is refused (theta stays).
  void refuse_while_frozen(std::int64_t task);
  /// After a task: the thetas that arrived while it ran are refused (theta changes only between
  /// tasks and must come from the task just run).
  void refuse_mid_task_arrivals();

 private:
  AfterTask no_theta(const UpdateScheduler::Due& due, const std::string& why);
  /// "" if `m` answers `due` (task, pair, method, theta it ran with), else why not.
  std::string wrong_update(const ffrig_lcm::theta_update_t& m,
                           const UpdateScheduler::Due& due) const;
  /// True (after a note) for a theta of a task already decided: a repeated answer.
  bool repeated_theta(const ffrig_lcm::theta_update_t& m);
  /// This controller's part of a message's vector: all of it, or on a multi-axis rig its row.
  Eigen::VectorXd own(const std::vector<double>& v) const;
  void decide(std::int64_t from_task, std::int64_t for_task, bool accepted,
              const std::string& reason);

  ControllerPorts ports_;
  MidTaskInbox& inbox_;
  TaskRepair& repair_;
  SessionSummary& summary_;
  Eigen::VectorXd theta_;
  // Covariance of theta_ (that of the update it came from; empty for theta_init): the stop rule
  // tests an update against its own covariance plus this (core/stop_rule.hpp).
  Eigen::MatrixXd theta_covariance_;
  std::vector<std::string> names_;
  // A multi-axis rig: this axis's parameters in the stacked theta (axis_parameters); empty else.
  std::vector<Eigen::Index> rows_;
  std::int64_t last_theta_latency_us_ = -1;
  std::int64_t converged_after_ = -1;
  std::set<std::pair<std::int64_t, std::uint64_t>> seen_thetas_;  // (task, FNV-1a) judged
};

}  // namespace ffrig::rig
