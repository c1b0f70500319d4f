#include "ffrig/basis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"

namespace ffrig {
namespace {

constexpr double kTs = 5e-4;

TEST(Basis, PaperBasisFunctions) {
  // psi_a = (1 - 2q^-1 + q^-2)/Ts^2, psi_s = (1 - 4q^-1 + 6q^-2 - 4q^-3 + q^-4)/Ts^4.
  const BasisFunction a = acceleration_basis(kTs), s = snap_basis(kTs);
  const std::vector<double> ea = {1, -2, 1}, es = {1, -4, 6, -4, 1};
  ASSERT_EQ(a.psi.size(), 3u);
  ASSERT_EQ(s.psi.size(), 5u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(a.psi[i] * kTs * kTs, ea[i], 1e-12);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(s.psi[i] * std::pow(kTs, 4), es[i], 1e-12);
  EXPECT_EQ(a.name, "a");
  EXPECT_EQ(velocity_basis(kTs).psi.size(), 2u);
  EXPECT_EQ(jerk_basis(kTs).psi.size(), 4u);
}

TEST(Basis, DifferencesDifferentiatePolynomialsExactly) {
  // The k-th backward difference of t^k / k! is Ts^k, so psi_k maps it to exactly 1 (after
  // the first k samples), whatever Ts.
  std::vector<double> t2(50), t4(50);
  for (std::size_t k = 0; k < 50; ++k) {
    const double t = static_cast<double>(k) * kTs;
    t2[k] = t * t / 2.0;
    t4[k] = t * t * t * t / 24.0;
  }
  const auto a = filter_signal(TransferFunction::fir(acceleration_basis(kTs).psi), t2);
  const auto s = filter_signal(TransferFunction::fir(snap_basis(kTs).psi), t4);
  for (std::size_t k = 2; k < 50; ++k) EXPECT_NEAR(a[k], 1.0, 1e-9) << k;
  // The 4th difference of a quartic cancels ~8 digits (values ~1e-8, coefficients ~1e13).
  for (std::size_t k = 4; k < 50; ++k) EXPECT_NEAR(s[k], 1.0, 1e-6) << k;
}

TEST(Basis, FeedforwardIsTheWeightedSum) {
  const Basis b({acceleration_basis(kTs), snap_basis(kTs)});
  const Eigen::Vector2d theta(22.0, 3e-5);
  const Polynomial f = b.feedforward(theta);
  ASSERT_EQ(f.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_DOUBLE_EQ(f[i], 22.0 * b[0].psi[i] + 3e-5 * b[1].psi[i]);
  EXPECT_EQ(b.names(), (std::vector<std::string>{"a", "s"}));
  EXPECT_THROW(b.feedforward(Eigen::Vector3d(1, 2, 3)), ConfigError);
}

TEST(Basis, UserPolynomialsAndErrors) {
  const Basis b({{"friction", Polynomial({1.0})}, acceleration_basis(kTs)});
  EXPECT_EQ(b.size(), 2u);
  EXPECT_THROW(Basis(std::vector<BasisFunction>{}), ConfigError);
  EXPECT_THROW(Basis({acceleration_basis(kTs), acceleration_basis(kTs)}), ConfigError);
  EXPECT_THROW(Basis({{"empty", Polynomial()}}), ConfigError);
  EXPECT_THROW(difference_basis("x", 2, 0.0), ConfigError);
}

}  // namespace
}  // namespace ffrig
