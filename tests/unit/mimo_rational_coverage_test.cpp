// The covariance of a multi-axis update with a rational entry over realizations, on the coupled
// two-mass stage of mimo_rational_setup.hpp (x <- x is B/A alone in its row, y <- x coupling):
// the 95 % intervals of every parameter cover theta0 at 0.95 within the Bonferroni-corrected
// binomial tolerance at an update from a data-sheet guess and at one from theta0, and the Monte
// Carlo spread at theta0 matches Table I's analogue within a std's sampling error. A modest m
// (label slow, its own binary): the tolerances are those of m realizations.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "ffrig/mimo_estimator.hpp"
#include "mimo_rational_setup.hpp"
#include "mimo_spread.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

constexpr int kRealizations = 200;

using test::Spread;

Spread spread(const test::RationalStage& s, Method method, const Eigen::VectorXd& theta, int m) {
  return test::mimo_spread(s.model, s.theta0, method, theta, m,
                           [&](const Eigen::VectorXd& t, std::int64_t task, std::uint64_t l) {
                             return test::rational_task(s, t, task, l);
                           });
}

// A data-sheet guess of x (motor 11 kg, load 9 kg, 65 Hz, damping 0.04), no coupling, y's mass
// 10 kg: tests/gantry/two_mass_gantry.toml's theta_init without its entry x <- y.
Eigen::VectorXd data_sheet(const test::RationalStage& s) {
  Eigen::VectorXd theta = s.theta_init;
  theta.head(5) = test::two_mass_entry(11.0, 9.0, 65.0, 0.04, s.Ts);
  return theta;
}

TEST(MimoRationalCoverageMonteCarlo, IntervalsCoverFromADataSheetGuessAndFromTheta0) {
  const test::RationalStage s = test::rational_stage(false);
  const std::vector<std::string> names = s.model.cff.names(s.model.axis_names);
  const Method methods[] = {Method::kMethod1, Method::kMethod2, Method::kProposed,
                            Method::kOptimal};
  const int m = kRealizations;
  const int cases = 4 * 2 * static_cast<int>(names.size());
  const double tol = test::bonferroni_z(cases) * std::sqrt(0.95 * 0.05 / m);
  for (const Eigen::VectorXd& theta : {data_sheet(s), s.theta0})
    for (Method method : methods) {
      const Spread sp = spread(s, method, theta, m);
      const char* from = theta == s.theta0 ? " from theta0" : " from the data sheet";
      std::cout << method_name(method) << from << ": coverage " << sp.coverage.transpose()
                << "\n  mean std / MC std " << sp.mean_std.cwiseQuotient(sp.mc_std).transpose()
                << "\n  corr(|error|, std) " << sp.error_std_correlation.transpose()
                << "\n  lambda^ / lambda " << sp.lambda_hat[0] / s.noise.lambda[0] << " "
                << sp.lambda_hat[1] / s.noise.lambda[1] << "\n";
      for (Eigen::Index i = 0; i < theta.size(); ++i)
        EXPECT_NEAR(sp.coverage[i], 0.95, tol)
            << method_name(method) << " " << names[static_cast<std::size_t>(i)] << from;
    }
}

TEST(MimoRationalCoverageMonteCarlo, TableIAnalogueMatchesTheSpread) {
  const test::RationalStage s = test::rational_stage(false);
  const int m = kRealizations;
  const double tol =
      test::bonferroni_z(3 * static_cast<int>(s.theta0.size())) / std::sqrt(2.0 * (m - 1));
  for (Method method : {Method::kMethod1, Method::kProposed, Method::kOptimal}) {
    const Spread sp = spread(s, method, s.theta0, m);
    const auto p = mimo_asymptotic_covariance(method, s.model, s.reference, s.noise.lambda,
                                              {s.theta0, s.theta0, s.theta0});
    ASSERT_TRUE(p.has_value());
    const Eigen::VectorXd theory = p->diagonal().cwiseSqrt();
    std::cout << method_name(method) << ": MC std / Table I "
              << sp.mc_std.cwiseQuotient(theory).transpose() << "\n";
    for (Eigen::Index i = 0; i < theory.size(); ++i)
      EXPECT_NEAR(sp.mc_std[i] / theory[i], 1.0, tol) << method_name(method) << " entry " << i;
  }
}

}  // namespace
}  // namespace ffrig
