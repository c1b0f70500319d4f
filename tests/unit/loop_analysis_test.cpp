// Feedback checks against loops whose margins follow by hand, and identities on the paper's loop.
#include "ffrig/loop_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTs = 1e-3;  // Nyquist 500 Hz

double rad_to_hz(double omega) { return omega / (2 * kPi * kTs); }
double deg(double rad) { return rad * 180.0 / kPi; }

// L = K q^-1 / (1 - q^-1) = K / (z - 1). On z = e^{jw}: z - 1 = 2j sin(w/2) e^{jw/2}, so
// |L| = K / (2 sin(w/2)) and arg L = -(90 deg + w/2). Gain crossover at w_c = 2 asin(K/2) with
// PM = 90 deg - w_c/2; arg L = -180 deg only at w = pi, where |L| = K/2: GM = 2/K at Nyquist.
// The closed-loop pole is z = 1 - K. |S|^2 = (2 - 2 cos w) / (1 + a^2 - 2 a cos w), a = 1 - K,
// grows with w (its derivative in cos w is -2 K^2 / (...)^2): max|S| = 2 / (2 - K) at Nyquist;
// |T|^2 = K^2 / (1 + a^2 - 2 a cos w) is largest at w = 0: max|T| = 1 at f = 0.
FeedbackChecks integrator_loop(double K) {
  return feedback_checks(TransferFunction({0.0, 1.0}, {1.0, -1.0}), TransferFunction({K}, {1.0}),
                         kTs);
}

TEST(LoopAnalysis, IntegratorLoopMatchesHandDerivedMargins) {
  const double K = 0.5;
  const FeedbackChecks c = integrator_loop(K);
  const double wc = 2 * std::asin(K / 2);
  EXPECT_TRUE(c.closed_loop_stable);
  EXPECT_NEAR(c.closed_loop_max_pole, 1 - K, 1e-12);
  ASSERT_EQ(c.gain_crossovers.size(), 1u);
  EXPECT_NEAR(c.f_phase_margin, rad_to_hz(wc), 1e-9);
  EXPECT_NEAR(c.phase_margin_deg, 90.0 - deg(wc / 2), 1e-9);
  ASSERT_EQ(c.phase_crossovers.size(), 1u);
  EXPECT_DOUBLE_EQ(c.f_gain_margin, 500.0);
  EXPECT_NEAR(c.gain_margin, 2 / K, 1e-12);
  EXPECT_NEAR(c.max_sensitivity, 2 / (2 - K), 1e-12);
  EXPECT_NEAR(c.f_max_sensitivity, 500.0, 1e-9);
  EXPECT_NEAR(c.modulus_margin, (2 - K) / 2, 1e-12);
  EXPECT_NEAR(c.max_complementary, 1.0, 1e-12);
  EXPECT_EQ(c.f_max_complementary, 0.0);
  EXPECT_TRUE(c.warnings.empty()) << c.warnings.front();
  EXPECT_DOUBLE_EQ(c.nyquist, 500.0);
}

// L = K q^-2 / (1 - q^-1) = K / (z (z - 1)): arg L = -(90 deg + 3w/2) reaches -180 deg at w = pi/3,
// where |L| = K / (2 sin(pi/6)) = K: GM = 1/K at f_N / 3. The gain crossover is w_c = 2 asin(K/2)
// as above, with PM = 90 deg - 3 w_c / 2. At Nyquist L = K/2 > 0: real, but no phase crossover.
TEST(LoopAnalysis, DelayedIntegratorHasItsPhaseCrossoverInside) {
  const double K = 0.5;
  const FeedbackChecks c = feedback_checks(TransferFunction({0.0, 0.0, 1.0}, {1.0, -1.0}),
                                           TransferFunction({K}, {1.0}), kTs);
  const double wc = 2 * std::asin(K / 2);
  ASSERT_EQ(c.phase_crossovers.size(), 1u);
  EXPECT_NEAR(c.f_gain_margin, 500.0 / 3, 1e-9);
  EXPECT_NEAR(c.gain_margin, 1 / K, 1e-12);
  ASSERT_EQ(c.gain_crossovers.size(), 1u);
  EXPECT_NEAR(c.phase_margin_deg, 90.0 - 1.5 * deg(wc), 1e-9);
  EXPECT_NEAR(c.f_phase_margin, rad_to_hz(wc), 1e-9);
  EXPECT_TRUE(c.closed_loop_stable);
}

TEST(LoopAnalysis, NoCrossoverMeansInfiniteMargins) {
  // L = 0.5 at every frequency: |L| never reaches 1, arg L is never -180 deg.
  const FeedbackChecks c = feedback_checks(TransferFunction({0.5}, {1.0}), TransferFunction(), kTs);
  EXPECT_TRUE(c.gain_crossovers.empty());
  EXPECT_TRUE(c.phase_crossovers.empty());
  EXPECT_TRUE(std::isinf(c.gain_margin));
  EXPECT_TRUE(std::isinf(c.phase_margin_deg));
  EXPECT_TRUE(std::isnan(c.f_gain_margin));
  EXPECT_TRUE(std::isnan(c.f_phase_margin));
  EXPECT_NEAR(c.max_sensitivity, 1 / 1.5, 1e-15);
  EXPECT_NEAR(c.max_complementary, 0.5 / 1.5, 1e-15);
  EXPECT_TRUE(c.warnings.empty());
  const auto lines = describe(c);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[1].find("gain margin infinite"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("phase margin infinite"), std::string::npos) << lines[1];
}

TEST(LoopAnalysis, WarnsPastEachConventionalLimit) {
  // K = 1.8: pole -0.8 (stable); max|S| = 2/0.2 = 10 > 2; GM = 2/1.8 (0.9 dB) < 6 dB;
  // PM = 90 deg - asin(0.9) = 25.8 deg < 30 deg.
  const FeedbackChecks c = integrator_loop(1.8);
  EXPECT_TRUE(c.closed_loop_stable);
  EXPECT_NEAR(c.max_sensitivity, 10.0, 1e-9);
  EXPECT_NEAR(c.phase_margin_deg, 90.0 - deg(std::asin(0.9)), 1e-9);
  ASSERT_EQ(c.warnings.size(), 3u);
  EXPECT_NE(c.warnings[0].find("max|S| = 10"), std::string::npos) << c.warnings[0];
  EXPECT_NE(c.warnings[1].find("gain margin 1.11"), std::string::npos) << c.warnings[1];
  EXPECT_NE(c.warnings[2].find("phase margin 25.8 deg"), std::string::npos) << c.warnings[2];
  // Just inside every limit: K = 0.9 has GM = 2.22 (6.9 dB), PM = 63 deg, max|S| = 1.82.
  EXPECT_TRUE(integrator_loop(0.9).warnings.empty());
}

TEST(LoopAnalysis, UnstableClosedLoopIsNamed) {
  const FeedbackChecks c = integrator_loop(2.5);  // pole 1 - K = -1.5
  EXPECT_FALSE(c.closed_loop_stable);
  EXPECT_NEAR(c.closed_loop_max_pole, 1.5, 1e-12);
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_NE(c.warnings[0].find("unstable"), std::string::npos) << c.warnings[0];
}

// The paper's loop: S + T = 1 and S (1 + L) = 1 at every grid point; the peaks against a dense
// linear scan with TransferFunction::at (another code path); L at each crossover.
TEST(LoopAnalysis, PaperLoopIdentitiesAndPeaks) {
  const RigConfig config = paper_setup();
  const TransferFunction P = true_plant(config);
  const TransferFunction& C = config.feedback;
  const std::vector<double> f = loop_frequency_grid(config.Ts);
  EXPECT_EQ(f.front(), 0.0);
  EXPECT_DOUBLE_EQ(f.back(), 0.5 / config.Ts);
  EXPECT_EQ(f.size(), 10002u);
  const LoopResponse r = loop_response(P, C, config.Ts, f);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_NEAR(std::abs(r.S[i] + r.T[i] - 1.0), 0.0, 1e-12) << "f = " << f[i];
    if (i > 0) {
      EXPECT_NEAR(std::abs(r.S[i] * (1.0 + r.L[i]) - 1.0), 0.0, 1e-9) << "f = " << f[i];
    }
  }
  EXPECT_EQ(std::abs(r.S[0]), 0.0);  // the plant's integrators: S(1) = 0, T(1) = 1
  EXPECT_NEAR(std::abs(r.T[0]), 1.0, 1e-12);

  const FeedbackChecks c = feedback_checks(P, C, config.Ts);
  EXPECT_TRUE(c.closed_loop_stable);
  // P and C evaluated apart in double (the expanded product P C would cancel near z = 1: its
  // coefficients are ~1e7 times its value at the crossover).
  auto L = [&](double w) { return P.at(std::polar(1.0, w)) * C.at(std::polar(1.0, w)); };
  double scan_s = 0, scan_t = 0;
  for (int i = 1; i <= 200000; ++i) {
    const double w = kPi * i / 200000.0;
    const std::complex<double> l = L(w);
    scan_s = std::max(scan_s, 1 / std::abs(1.0 + l));
    scan_t = std::max(scan_t, std::abs(l / (1.0 + l)));
  }
  EXPECT_GE(c.max_sensitivity, scan_s * (1 - 1e-9));
  EXPECT_LE(c.max_sensitivity, scan_s * (1 + 1e-4));
  EXPECT_GE(c.max_complementary, scan_t * (1 - 1e-9));
  EXPECT_LE(c.max_complementary, scan_t * (1 + 1e-4));
  ASSERT_FALSE(c.gain_crossovers.empty());
  for (const LoopCrossover& x : c.gain_crossovers) {
    const std::complex<double> l = L(2 * kPi * x.f * config.Ts);
    EXPECT_NEAR(std::abs(l), 1.0, 1e-9);
    EXPECT_NEAR(x.margin, deg(std::arg(-l)), 1e-6);
  }
  for (const LoopCrossover& x : c.phase_crossovers) {
    const std::complex<double> l = L(2 * kPi * x.f * config.Ts);
    EXPECT_NEAR(std::abs(std::arg(-l)), 0.0, 1e-6);
    EXPECT_NEAR(x.margin * std::abs(l), 1.0, 1e-6);
  }
}

TEST(LoopAnalysis, AZeroAndAPoleAtDcLeaveThePeaksDefined) {
  // L = K (1 - q^-1) q^-1 / (1 - q^-1)^2 = K / (z - 1) with the factor (1 - q^-1) not cancelled:
  // S and T are 0/0 at f = 0, and elsewhere those of the integrator loop (max|S| = 2/(2 - K)).
  const double K = 0.5;
  const FeedbackChecks c = feedback_checks(TransferFunction({0.0, 1.0, -1.0}, {1.0, -2.0, 1.0}),
                                           TransferFunction({K}, {1.0}), kTs);
  EXPECT_NEAR(c.max_sensitivity, 2 / (2 - K), 1e-12);
  EXPECT_NEAR(c.max_complementary, 1.0, 1e-6);  // |T| -> 1 as f -> 0
  EXPECT_GT(c.f_max_complementary, 0.0);
}

TEST(LoopAnalysis, RefusesABadSampleTime) {
  EXPECT_THROW(loop_frequency_grid(0.0), ConfigError);
  EXPECT_THROW(loop_frequency_grid(std::nan("")), ConfigError);
}

}  // namespace
}  // namespace ffrig
