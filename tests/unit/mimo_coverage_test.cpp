// The covariance of a multi-axis update over realizations (mimo_estimator.hpp), on the coupled
// H-drive of mimo_setup.hpp: the 95 % intervals of every parameter, the coupling entries
// included, cover theta0 at 0.95 within the Bonferroni-corrected binomial tolerance for m1, m2,
// prop and opt, at the first update (from theta_init: no coupling yet, G diagonal) and at an
// update from theta0 (G coupled, the converged loop); and Table I's analogue matches the
// Monte Carlo spread. Label slow (its own binary).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "ffrig/mimo_estimator.hpp"
#include "mimo_setup.hpp"
#include "mimo_spread.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

using test::Spread;

Spread spread(const test::HDrive& s, Method method, const Eigen::VectorXd& theta, int m) {
  return test::mimo_spread(s.model, s.theta0, method, theta, m,
                           [&](const Eigen::VectorXd& t, std::int64_t task, std::uint64_t l) {
                             return test::hdrive_task(s, t, task, l);
                           });
}

constexpr int kRealizations = 200;

TEST(MimoCoverageMonteCarlo, IntervalsCoverAtTheFirstAndTheConvergedUpdate) {
  const Method methods[] = {Method::kMethod1, Method::kMethod2, Method::kProposed,
                            Method::kOptimal};
  const test::HDrive h = test::hdrive();
  const std::vector<std::string> names = h.model.cff.names(h.model.axis_names);
  const int m = kRealizations;
  const int cases = 4 * 2 * static_cast<int>(names.size());
  const double tol = test::bonferroni_z(cases) * std::sqrt(0.95 * 0.05 / m);
  for (const Eigen::VectorXd& theta : {h.theta_init, h.theta0})
    for (Method method : methods) {
      const Spread s = spread(h, method, theta, m);
      std::cout << method_name(method) << (theta == h.theta0 ? " from theta0:" : " from init:")
                << " coverage " << s.coverage.transpose() << "\n";
      for (Eigen::Index i = 0; i < theta.size(); ++i)
        EXPECT_NEAR(s.coverage[i], 0.95, tol)
            << method_name(method) << " theta_" << names[static_cast<std::size_t>(i)]
            << (theta == h.theta0 ? " from theta0" : " from theta_init");
    }
}

TEST(MimoCoverageMonteCarlo, TableIAnalogueMatchesTheSpread) {
  // MC std against Table I's analogue within z of a std's relative sampling error,
  // 1/sqrt(2 (m - 1)).
  const test::HDrive h = test::hdrive();
  const int m = kRealizations;
  const double tol = test::bonferroni_z(3 * 6) / std::sqrt(2.0 * (m - 1));
  for (Method method : {Method::kMethod1, Method::kProposed, Method::kOptimal}) {
    const Spread s = spread(h, method, h.theta0, m);
    const auto p = mimo_asymptotic_covariance(method, h.model, h.reference, h.noise.lambda,
                                              {h.theta0, h.theta0, h.theta0});
    ASSERT_TRUE(p.has_value());
    const Eigen::VectorXd theory = p->diagonal().cwiseSqrt();
    std::cout << method_name(method) << ": MC std / Table I "
              << s.mc_std.cwiseQuotient(theory).transpose() << "\n";
    for (Eigen::Index i = 0; i < theory.size(); ++i)
      EXPECT_NEAR(s.mc_std[i] / theory[i], 1.0, tol) << method_name(method) << " entry " << i;
  }
}

}  // namespace
}  // namespace ffrig
