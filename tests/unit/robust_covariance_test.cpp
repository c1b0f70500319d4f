// The noise-colour model (robust_covariance.hpp): an AR(1) recovered within its sampling
// error, white noise of order 0, the inverse filter, the Parzen window and the coloured sandwich
// against the exact variance of a known autocovariance.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "ffrig/robust_covariance.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

TEST(NoiseColour, RecoversAnAr1WithinSamplingErrorAndWhiteNoiseIsOrderZero) {
  // x(t) = 0.6 x(t - 1) + e(t): A = 1 - 0.6 q^-1. Yule-Walker's a_1 has std sqrt((1 - 0.36) /
  // N) = 0.0057 at N = 20000; 4 std.
  const std::size_t n = 20000;
  const std::vector<double> e = test::noise(n, 7);
  std::vector<double> x(n);
  for (std::size_t t = 0; t < n; ++t) x[t] = e[t] + (t ? 0.6 * x[t - 1] : 0.0);
  const NoiseColour c = fit_noise_colour(x.data(), n, 10);
  ASSERT_EQ(c.order(), 1);
  EXPECT_NEAR(c.a[1], -0.6, 4 * 0.0057);
  // Innovation variance 1 (relative sampling error sqrt(2 / N) = 0.01).
  EXPECT_NEAR(c.innovation_variance, 1.0, 0.04);
  // BIC's false order >= 1 on white noise: P(chi^2_1 > log N = 9.9) ~ 0.002 per order.
  EXPECT_EQ(fit_noise_colour(e.data(), n, 10).order(), 0);
}

TEST(NoiseColour, InverseUndoesTheFilter) {
  NoiseColour c;
  c.a = {1.0, -0.5, 0.2};
  std::vector<double> x = test::noise(50, 3), y = x;
  apply_ar(c, y);
  EXPECT_NEAR(y[1], x[1] - 0.5 * x[0], 1e-15);  // by hand
  EXPECT_NEAR(y[2], x[2] - 0.5 * x[1] + 0.2 * x[0], 1e-15);
  apply_inverse_ar(c, y.data(), y.size());
  for (std::size_t t = 0; t < x.size(); ++t) EXPECT_NEAR(y[t], x[t], 1e-12);
}

TEST(NoiseColour, ColouredSandwichIsTheExactVarianceForAKnownAutocovariance) {
  // delta = K sum_t z(t) rho(t) with rho an MA(1) (gamma(0) = 1.25, gamma(1) = 0.5): the exact
  // variance is K [sum_s sum_t z(s) z(t) gamma(s - t)] K^T; the Parzen weight of lag 1 at a
  // width M is k(1 / M), here by hand for M = 4: 1 - 6/16 + 6/64 = 0.71875.
  const Eigen::Index n = 40;
  const Eigen::MatrixXd z = Eigen::MatrixXd::Random(n, 1);
  NoiseColour c;
  c.a = {1.0, 0.1};
  c.autocovariance = {1.25, 0.5, 0.0, 0.0};
  const Eigen::MatrixXd k = Eigen::MatrixXd::Constant(1, 1, 2.0);
  double exact = 0.0;
  for (Eigen::Index s = 0; s < n; ++s)
    for (Eigen::Index t = 0; t < n; ++t) {
      const auto lag = std::abs(s - t);
      const double g = lag == 0 ? 1.25 : lag == 1 ? 0.71875 * 0.5 : 0.0;
      exact += z(s) * z(t) * g;
    }
  EXPECT_DOUBLE_EQ(parzen_window(0.25), 0.71875);
  EXPECT_NEAR(coloured_sandwich(c, k, z)(0, 0), 4.0 * exact, 1e-12 * std::abs(exact) + 1e-14);
}

}  // namespace
}  // namespace ffrig
