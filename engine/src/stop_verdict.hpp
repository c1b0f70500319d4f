// The stop rule on an in-process session's update, one piece of code for the one-axis session
// (InProcessSession) and the multi-axis one (MimoSession): the outcome's verdict (the Wald test,
// converged, whether the session ends) and, once tuning has converged under stop = "keep" /
// "end", that theta stays and why. The rig's controller applies the same core rule
// (apply_stop_rule, theta_kept_reason) to the update it receives.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "ffrig/stop_rule.hpp"

namespace ffrig {

/// Fills `out`'s wald, converged, session_ends and theta_kept for the update (delta, its
/// covariance) from task `out.task`; returns why theta is kept (the decision's reason), or
/// nullopt when the update goes on to the guard.
template <class Outcome>
std::optional<std::string> record_stop_verdict(const StopRule& rule, const Eigen::VectorXd& delta,
                                               const Eigen::MatrixXd& covariance,
                                               const Eigen::MatrixXd& theta_covariance,
                                               std::int64_t& converged_after, Outcome& out) {
  const StopVerdict stop =
      apply_stop_rule(rule, delta, covariance, theta_covariance, out.task, converged_after);
  out.wald = stop.wald;
  out.converged = stop.converged;
  out.session_ends = stop.converged && stop.end_session;
  out.theta_kept = stop.keep_theta;
  if (!stop.keep_theta) return std::nullopt;
  return theta_kept_reason(rule, converged_after);
}

}  // namespace ffrig
