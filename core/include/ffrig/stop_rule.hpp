// When tuning is done: a Wald test of the update theta^Delta = theta^{j+1} - theta^j. The null
// is "the loop is tuned": theta^j is itself a converged estimate, theta^j = theta0 + eta_j, with
// eta_j the error of the update that produced it (covariance P_{j-1}, from task j-1's noise), and
// theta^{j+1} = theta0 + eta_{j+1} (covariance P_j, the update's own, from task j's noise). The
// two errors come from different tasks' noise, so to first order they are independent and
//   cov(theta^Delta) = P_j + P_{j-1}
// (docs: alarms, "The stop rule"). Testing against P_j alone (about half of it) calls a converged
// update significant far more often than the level says. theta^j that no update produced (the
// start value, set by the user) is exact: P_{j-1} = 0, and the null is then theta^j = theta0
// itself. Under the null T = delta^T cov^-1 delta is chi^2 with n_theta degrees of freedom, so an
// update with T below the (1 - level) quantile is statistically insignificant. The session (and
// the rig's controller) then report "converged after task j" and, by the policy, keep tuning,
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
/// The covariance the test uses: the update's own plus that of theta^j (`theta_covariance`,
/// the covariance of the update that produced theta^j; empty for a theta^j no update produced).
/// @throws ConfigError for sizes that do not match.
Eigen::MatrixXd update_difference_covariance(const Eigen::MatrixXd& covariance,
                                             const Eigen::MatrixXd& theta_covariance);

/// The rule on the update from `task` (delta, its covariance, the covariance of theta^j as in
/// update_difference_covariance); `converged_after` (-1 until then) records the task of the
/// first insignificant update.
/// Why an update is not applied once tuning has converged (stop = "keep" / "end"):
/// "converged after task j (stop = \"keep\"): theta kept".
std::string theta_kept_reason(const StopRule& rule, std::int64_t converged_after);

StopVerdict apply_stop_rule(const StopRule& rule, const Eigen::VectorXd& delta,
                            const Eigen::MatrixXd& covariance,
                            const Eigen::MatrixXd& theta_covariance, std::int64_t task,
                            std::int64_t& converged_after);

}  // namespace ffrig
