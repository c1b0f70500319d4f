// The covariance of a rational update (rational_estimator.hpp) over realizations: the 95 %
// intervals cover theta0 at 0.95 within the binomial sampling error, at the first update (from the
// rigid-body theta_init) and at an update from theta0 (the converged loop), and Table I's rational
// analogue (rational_theory.hpp) matches the spread. Label slow (its own binary): ~2 min.
#include <gtest/gtest.h>

#include <cmath>

#include "ffrig/rational_estimator.hpp"
#include "ffrig/rational_theory.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

struct Spread {
  Eigen::VectorXd coverage, mc_std;
};

Spread spread(const RigConfig& c, Method method, const Eigen::VectorXd& theta, int m) {
  const LoopModel model = loop_model(c);
  EstimatorConfig est = c.estimator;
  est.method = method;
  const Eigen::Index n = theta.size();
  Spread s{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  Eigen::MatrixXd th(m, n);
  for (int l = 0; l < m; ++l) {
    const auto realization = static_cast<std::uint64_t>(l);
    const TaskData first = test::paper_task(c, theta, 0, realization);
    const TaskData second = test::paper_task(c, theta, 1, realization);
    const Update u = estimate_update(model, est, first, &second);
    th.row(l) = u.theta_next.transpose();
    for (Eigen::Index i = 0; i < n; ++i)
      s.coverage[i] +=
          (u.ci95_low[i] <= c.theta0[i] && c.theta0[i] <= u.ci95_high[i]) / static_cast<double>(m);
  }
  const Eigen::RowVectorXd mean = th.colwise().mean();
  s.mc_std = ((th.rowwise() - mean).colwise().squaredNorm() / (m - 1)).cwiseSqrt().transpose();
  return s;
}

TEST(RationalCovarianceMonteCarlo, IntervalsCoverAtTheFirstAndTheConvergedUpdate) {
  const int m = 200;
  const Method methods[] = {Method::kMethod1, Method::kMethod2, Method::kProposed,
                            Method::kOptimal};
  const RigConfig c = test::two_mass_setup();
  const int cases = 4 * 2 * 5;
  const double tol = test::bonferroni_z(cases) * std::sqrt(0.95 * 0.05 / m);
  for (const Eigen::VectorXd& theta : {c.theta_init, c.theta0})
    for (Method method : methods) {
      const Spread s = spread(c, method, theta, m);
      for (Eigen::Index i = 0; i < theta.size(); ++i)
        EXPECT_NEAR(s.coverage[i], 0.95, tol)
            << method_name(method) << " theta_" << c.basis[static_cast<std::size_t>(i)].name
            << " from theta_" << c.basis[static_cast<std::size_t>(i)].name << " = " << theta[i];
    }
}

TEST(RationalCovarianceMonteCarlo, TableIMatchesTheSpread) {
  // MC std against the rational Table I within z of a std's relative sampling error,
  // 1/sqrt(2 (m - 1)); ls has no Table I entry, and says why. m2's includes its second task's
  // instrument noise (rational_theory.cpp).
  const int m = 200;
  const RigConfig c = test::two_mass_setup();
  const LoopModel model = loop_model(c);
  const double tol = test::bonferroni_z(3 * 5) / std::sqrt(2.0 * (m - 1));
  EXPECT_TRUE(rational_theory_unavailable(Method::kMethod2).empty());
  EXPECT_FALSE(rational_theory_unavailable(Method::kLeastSquares).empty());
  EXPECT_FALSE(asymptotic_covariance(Method::kLeastSquares, model, reference_signal(c),
                                     c.noise.lambda, {c.theta0, c.theta0, c.theta0})
                   .has_value());
  for (Method method : {Method::kMethod1, Method::kMethod2, Method::kOptimal}) {
    const Spread s = spread(c, method, c.theta0, m);
    const auto p = asymptotic_covariance(method, model, reference_signal(c), c.noise.lambda,
                                         {c.theta0, c.theta0, c.theta0});
    ASSERT_TRUE(p.has_value());
    const Eigen::VectorXd theory = (p->diagonal() / static_cast<double>(c.samples)).cwiseSqrt();
    for (Eigen::Index i = 0; i < theory.size(); ++i)
      EXPECT_NEAR(s.mc_std[i] / theory[i], 1.0, tol)
          << method_name(method) << " theta_" << c.basis[static_cast<std::size_t>(i)].name;
  }
}

}  // namespace
}  // namespace ffrig
