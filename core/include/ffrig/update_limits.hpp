// The controller's guard on a theta: it is applied only between tasks, only if finite, strictly
// inside its bounds and sign constraints, and a bounded step from the current theta, and only
// if computed from the task just run. Shared by the in-process engine and ffrig-controller so
// that both decide alike; the same bounds check refuses a bad theta_init at start.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ffrig {

/// A parameter's allowed sign. -0 counts as 0: it is neither positive nor negative.
enum class SignConstraint {
  kAny,
  kPositive,  ///< theta_i > 0
  kNegative,  ///< theta_i < 0
};
/// "any", "positive", "negative".
const char* sign_name(SignConstraint s);
/// @throws ConfigError naming the valid values.
SignConstraint parse_sign(const std::string& name);

struct UpdateLimits {
  /// Per-parameter bounds, exclusive: lower_i < theta_i < upper_i (empty = none).
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
  /// Per-parameter sign (empty = any).
  std::vector<SignConstraint> sign;
  /// A step may move theta_i by at most max(max_relative_step |theta_i|, min_step_i,
  /// interval_steps h_i), h_i the half-width of the update's own 95 % interval (1.96 std_i):
  /// relative where theta_i is large; at and near zero, where a relative limit is 0, an absolute
  /// floor of the user's (min_step) or, without one, of the data's: a step within a few
  /// half-widths of the estimate's own uncertainty is what the data say, not a wild step.
  double max_relative_step = 10.0;
  Eigen::VectorXd min_step;  ///< [units of theta_i] per parameter (empty = 0)
  /// [-] finite, >= 0 (0: no floor from the interval, only min_step)
  double interval_steps = 4.0;
};

struct UpdateDecision {
  bool accepted = false;
  std::string reason;  ///< why it was rejected ("" if accepted)
};

/// "" if every entry of `theta` is finite and inside the bounds and signs of `limits`, else what
/// is wrong with the first entry that is not ("theta_a = -0 is not above its lower bound 0").
/// `names` label the parameters.
std::string outside_limits(const UpdateLimits& limits, const Eigen::VectorXd& theta,
                           const std::vector<std::string>& names);

/// Checks a proposed theta against the limits; `names` label the parameters in the reason.
/// `std`: the update's std per parameter (its 95 % half-width is 1.96 std), for the floor of
/// interval_steps; empty, or a non-finite or negative entry: no floor from the interval.
UpdateDecision check_update(const UpdateLimits& limits, const Eigen::VectorXd& current,
                            const Eigen::VectorXd& proposed, const std::vector<std::string>& names,
                            const Eigen::VectorXd& std = Eigen::VectorXd());

/// Makes every -0 in `theta` +0 (in place, no allocation): a passed update is applied so, one
/// bit pattern for zero, so that theta_prev comparisons and logged bits agree.
void canonicalize_zeros(Eigen::VectorXd& theta);

/// "" if the limits themselves are sound for `n` parameters (sizes, no NaN, lower < upper, a
/// finite positive relative step, finite non-negative floors); else what is wrong, naming the
/// [limits] key.
std::string limits_problem(const UpdateLimits& limits, Eigen::Index n);

}  // namespace ffrig
