// The controller's guard on a new theta: it is applied only between tasks, only if finite,
// within bounds and step limits, and computed from the task just run. Shared by the in-process
// engine and ffrig-controller so that both decide alike.
#pragma once

#include <Eigen/Core>
#include <string>

namespace ffrig {

struct UpdateLimits {
  Eigen::VectorXd lower;  ///< per-parameter lower bound (empty = none)
  Eigen::VectorXd upper;  ///< per-parameter upper bound (empty = none)
  /// Largest accepted |theta_next_i - theta_i| / |theta_i| (for theta_i = 0: no limit).
  double max_relative_step = 10.0;
};

struct UpdateDecision {
  bool accepted = false;
  std::string reason;  ///< why it was rejected ("" if accepted)
};

/// Checks a proposed theta against the limits; `names` label the parameters in the reason.
UpdateDecision check_update(const UpdateLimits& limits, const Eigen::VectorXd& current,
                            const Eigen::VectorXd& proposed, const std::vector<std::string>& names);

}  // namespace ffrig
