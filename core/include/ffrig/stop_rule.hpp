// When tuning is done: a Wald test of theta^Delta against its data-based covariance. Under
// "the loop is tuned" (theta^Delta_0 = 0) T = delta^T cov^-1 delta is chi^2 with n_theta degrees
// of freedom, so an update with T below the (1 - level) quantile is statistically
// insignificant: theta^j cannot be told from theta^{j+1} at that level. The session (and the
// rig's controller) then report "converged after task j" and, by the policy, keep tuning,
// keep theta from then on, or end the session.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace ffrig {

enum class StopPolicy {
  kNever,  ///< `never`: report convergence, keep tuning (the default)
  kKeep,   ///< `keep`: from the first insignificant update on, theta stays as it is
  kEnd,    ///< `end`: the session ends after the task of the first insignificant update
};

struct StopRule {
  StopPolicy policy = StopPolicy::kNever;
  double level = 0.05;  ///< significance level of the Wald test, in (0, 1)
};

/// "never", "keep", "end".
const char* stop_policy_name(StopPolicy p);
/// @throws ConfigError naming the valid policies.
StopPolicy parse_stop_policy(const std::string& name);

struct WaldTest {
  double statistic = 0.0;   ///< T = delta^T cov^-1 delta
  double critical = 0.0;    ///< chi^2_{n_theta} quantile at 1 - level
  double p_value = 1.0;     ///< P(chi^2_{n_theta} > T)
  bool significant = true;  ///< T > critical: the update moves theta
};

/// The test of one update. A singular or non-finite covariance gives a significant update (no
/// evidence of convergence). @throws ConfigError for sizes that do not match or a level
/// outside (0, 1).
WaldTest wald_test(const Eigen::VectorXd& delta, const Eigen::MatrixXd& covariance, double level);

/// What the stop rule says after an update, for the in-process session and the rig's
/// controller alike.
struct StopVerdict {
  WaldTest wald;
  bool converged = false;    ///< this is the first insignificant update: converged after `task`
  bool keep_theta = false;   ///< keep / end once converged: do not apply this update
  bool end_session = false;  ///< end once converged: the session ends after `task`
};
/// The rule on the update from `task` (delta, its covariance); `converged_after` (-1 until
/// then) records the task of the first insignificant update.
StopVerdict apply_stop_rule(const StopRule& rule, const Eigen::VectorXd& delta,
                            const Eigen::MatrixXd& covariance, std::int64_t task,
                            std::int64_t& converged_after);

}  // namespace ffrig
