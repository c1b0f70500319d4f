#include "ffrig/transfer_function.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

const TransferFunction kG(Polynomial({0.0, 0.3, 0.1}), Polynomial({1.0, -1.2, 0.5}));
const TransferFunction kK(Polynomial({2.0, -1.0}), Polynomial({1.0, -0.4}));

void expect_close(const std::vector<double>& a, const std::vector<double>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], tol) << "sample " << k;
}

TEST(TransferFunction, NormalisesTheDenominator) {
  const TransferFunction g(Polynomial({2.0, 4.0}), Polynomial({2.0, -1.0}));
  EXPECT_EQ(g.den().coefficients(), (std::vector<double>{1.0, -0.5}));
  EXPECT_EQ(g.num().coefficients(), (std::vector<double>{1.0, 2.0}));
  EXPECT_THROW(TransferFunction(Polynomial({1.0}), Polynomial({0.0, 1.0})), ConfigError);
}

TEST(TransferFunction, SeriesImpulseResponseIsTheConvolution) {
  const std::size_t n = 200;
  const auto hg = filter_signal(kG, test::impulse(n));
  const auto hk = filter_signal(kK, test::impulse(n));
  expect_close(filter_signal(kG.series(kK), test::impulse(n)), test::convolve(hg, hk, n), 1e-12);
}

TEST(TransferFunction, ParallelImpulseResponseIsTheSum) {
  const std::size_t n = 200;
  const auto hg = filter_signal(kG, test::impulse(n));
  const auto hk = filter_signal(kK, test::impulse(n));
  std::vector<double> sum(n);
  for (std::size_t k = 0; k < n; ++k) sum[k] = hg[k] + hk[k];
  expect_close(filter_signal(kG.parallel(kK), test::impulse(n)), sum, 1e-12);
}

TEST(TransferFunction, FeedbackMatchesFrequencyResponse) {
  const TransferFunction cl = kG.feedback(kK);
  for (double w : {0.01, 0.3, 1.0, 2.5}) {
    const std::complex<double> z = std::polar(1.0, w);
    const std::complex<double> expected = kG.at(z) / (1.0 + kG.at(z) * kK.at(z));
    EXPECT_NEAR(std::abs(cl.at(z) - expected), 0.0, 1e-12) << "w = " << w;
  }
}

TEST(TransferFunction, InverseCancels) {
  const std::size_t n = 100;
  const auto h = filter_signal(kK.series(kK.inverse()), test::impulse(n));
  expect_close(h, test::impulse(n), 1e-12);
  EXPECT_THROW(kG.inverse(), ConfigError);  // strictly proper: inverse not causal
}

TEST(TransferFunction, DcGainPolesZerosStability) {
  // G = (0.3 q^-1 + 0.1 q^-2) / (1 - 1.2 q^-1 + 0.5 q^-2): DC gain 0.4 / 0.3.
  EXPECT_DOUBLE_EQ(kG.dc_gain(), 0.4 / 0.3);
  // Poles: z^2 - 1.2 z + 0.5 = 0, |z| = sqrt(0.5).
  for (const auto& p : kG.poles()) EXPECT_NEAR(std::abs(p), std::sqrt(0.5), 1e-14);
  EXPECT_TRUE(kG.is_stable());
  // Zero: 0.3 z + 0.1 = 0.
  ASSERT_EQ(kG.zeros().size(), 1u);
  EXPECT_NEAR(kG.zeros()[0].real(), -1.0 / 3.0, 1e-14);
  EXPECT_FALSE(TransferFunction(Polynomial({1.0}), Polynomial({1.0, -1.01})).is_stable());
  EXPECT_TRUE(std::isinf(TransferFunction(Polynomial({1.0}), Polynomial({1.0, -1.0})).dc_gain()));
  EXPECT_TRUE(kG.strictly_proper());
  EXPECT_FALSE(kK.strictly_proper());
}

TEST(TransferFunction, SchurCohnAgreesWithTheEigenvalues) {
  // Random denominators of degree 1..10, scaled so that about half are stable; cases with a
  // root within 1e-9 of the unit circle are left out (rounding may decide either way there).
  std::mt19937_64 rng(42);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  int stable = 0, unstable = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + trial % 10;
    std::vector<double> c(static_cast<std::size_t>(n) + 1);
    c[0] = 1.0;
    const double scale = 0.6 + 0.8 * uniform();
    Polynomial p({1.0});
    for (int i = 0; i < n; ++i) p = p * Polynomial({1.0, -scale * (2.0 * uniform() - 1.0)});
    if (trial % 3 == 0) p = Polynomial({1.0, -1.9 * scale, 0.95 * scale * scale}) * p;  // complex
    const double pole = TransferFunction(Polynomial({1.0}), p).max_pole_magnitude();
    if (std::abs(pole - 1.0) < 1e-9) continue;
    EXPECT_EQ(schur_cohn_stable(p), pole < 1.0) << trial << ": max |pole| " << pole;
    (pole < 1.0 ? stable : unstable)++;
  }
  EXPECT_GT(stable, 300);
  EXPECT_GT(unstable, 300);
  // Poles at the boundary and beyond, and degenerate input.
  EXPECT_FALSE(schur_cohn_stable(Polynomial({1.0, -1.0})));
  EXPECT_FALSE(schur_cohn_stable(Polynomial({1.0, -2.0, 1.0})));
  EXPECT_TRUE(schur_cohn_stable(Polynomial({1.0, -1.999, 0.999001})));  // 0.9995 +- 0.0005
  EXPECT_TRUE(schur_cohn_stable(Polynomial({2.0})));
  EXPECT_FALSE(schur_cohn_stable(Polynomial({1.0, NAN})));
}

}  // namespace
}  // namespace ffrig
