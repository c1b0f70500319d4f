#include "ffrig/stop_rule.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

#include "ffrig/enum_names.hpp"
#include "ffrig/errors.hpp"

namespace ffrig {

namespace {
constexpr EnumName<StopPolicy> kStopPolicyNames[] = {
    {StopPolicy::kNever, "never"}, {StopPolicy::kKeep, "keep"}, {StopPolicy::kEnd, "end"}};

// The chi-square quantile of the test, a function of n and the level alone: boost inverts the
// incomplete gamma for it (most of a test's cost), so each thread keeps its last one.
double critical_value(const boost::math::chi_squared& chi2, double level) {
  thread_local double last_n = -1.0, last_level = -1.0, last = 0.0;
  if (chi2.degrees_of_freedom() != last_n || level != last_level) {
    last = boost::math::quantile(boost::math::complement(chi2, level));
    last_n = chi2.degrees_of_freedom();
    last_level = level;
  }
  return last;
}
void require_same_shape(const Eigen::MatrixXd& covariance,
                        const Eigen::MatrixXd& theta_covariance) {
  if (theta_covariance.rows() != covariance.rows() || theta_covariance.cols() != covariance.cols())
    throw ConfigError(fmt::format("stop rule: the update's covariance is {}x{}, theta^j's {}x{}",
                                  covariance.rows(), covariance.cols(), theta_covariance.rows(),
                                  theta_covariance.cols()));
}
}  // namespace

const char* stop_policy_name(StopPolicy p) { return name_in(kStopPolicyNames, p); }

StopPolicy parse_stop_policy(const std::string& name) {
  return parse_in(kStopPolicyNames, name, "stop policy");
}

WaldTest wald_test(const Eigen::VectorXd& delta, const Eigen::MatrixXd& covariance, double level) {
  if (!(level > 0.0 && level < 1.0))
    throw ConfigError(fmt::format("stop_level = {} must lie in (0, 1)", level));
  const Eigen::Index n = delta.size();
  if (n == 0 || covariance.rows() != n || covariance.cols() != n)
    throw ConfigError(fmt::format("wald_test: delta has {} entries, the covariance is {}x{}", n,
                                  covariance.rows(), covariance.cols()));
  const boost::math::chi_squared chi2(static_cast<double>(n));
  WaldTest t;
  t.critical = critical_value(chi2, level);
  // In units of the std: theta_a ~ 22 and theta_s ~ 3e-5 differ by 12 orders of magnitude.
  // The vectors, the matrix and the factorization are this thread's scratch, assigned the same
  // expressions (the same bits): a study tests every update, with the same n each time.
  thread_local Eigen::VectorXd sd, d, solved;
  thread_local Eigen::MatrixXd c;
  thread_local Eigen::LDLT<Eigen::MatrixXd> ldlt;
  sd = covariance.diagonal().cwiseSqrt();
  if (!delta.allFinite() || !covariance.allFinite() || !(sd.minCoeff() > 0.0)) {
    t.statistic = INFINITY;
    t.p_value = 0.0;
    return t;
  }
  d = delta.cwiseQuotient(sd);
  c = sd.cwiseInverse().asDiagonal() * covariance * sd.cwiseInverse().asDiagonal();
  ldlt.compute(c);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff())) {
    t.statistic = INFINITY;
    t.p_value = 0.0;
    return t;
  }
  solved = ldlt.solve(d);
  t.statistic = d.dot(solved);
  t.p_value = boost::math::cdf(boost::math::complement(chi2, t.statistic));
  t.significant = !(t.statistic <= t.critical);
  return t;
}

Eigen::MatrixXd update_difference_covariance(const Eigen::MatrixXd& covariance,
                                             const Eigen::MatrixXd& theta_covariance) {
  if (theta_covariance.size() == 0) return covariance;
  require_same_shape(covariance, theta_covariance);
  return covariance + theta_covariance;
}

StopVerdict apply_stop_rule(const StopRule& rule, const Eigen::VectorXd& delta,
                            const Eigen::MatrixXd& covariance,
                            const Eigen::MatrixXd& theta_covariance, std::int64_t task,
                            std::int64_t& converged_after) {
  StopVerdict v;
  // covariance + theta_covariance into this thread's scratch (the same sum, no allocation).
  thread_local Eigen::MatrixXd sum;
  if (theta_covariance.size() == 0) {
    v.wald = wald_test(delta, covariance, rule.level);
  } else {
    require_same_shape(covariance, theta_covariance);
    sum = covariance + theta_covariance;
    v.wald = wald_test(delta, sum, rule.level);
  }
  if (converged_after < 0 && !v.wald.significant) {
    converged_after = task;
    v.converged = true;
  }
  const bool done = converged_after >= 0;
  v.keep_theta = done && rule.policy != StopPolicy::kNever;
  v.end_session = done && rule.policy == StopPolicy::kEnd;
  return v;
}

std::string theta_kept_reason(const StopRule& rule, std::int64_t converged_after) {
  return fmt::format("converged after task {} (stop = \"{}\"): theta kept", converged_after,
                     stop_policy_name(rule.policy));
}

}  // namespace ffrig
