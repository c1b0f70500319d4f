// The advice when the basis cannot hold the stage (basis_advice.hpp): the residual's peak, the
// words of both advices, and what issue 25's two-mass stage (examples/two_mass/issue25_stage.toml)
// now prints: prop's refusal names the pole and the rational basis; with a basis that keeps
// the loop filter stable, the model-set warning names the frequency of the missed error.
#include "ffrig/basis_advice.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "ffrig/closed_loop.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/instruments.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<double> white(std::size_t n, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> d(0.0, 1.0);
  std::vector<double> w(n);
  for (double& v : w) v = d(gen);
  return w;
}

// A broadband r (a random walk) through a lightly damped 60 Hz band-pass, plus white noise.
struct Driven {
  std::vector<double> r, w;
};
Driven driven(double hz, double Ts, std::uint32_t seed) {
  const std::vector<double> step = white(6000, seed), noise = white(6000, seed + 1);
  const double rad = std::exp(-0.05 * 2 * kPi * hz * Ts), wd = 2 * kPi * hz * Ts;
  const double a1 = -2 * rad * std::cos(wd), a2 = rad * rad;
  Driven d{std::vector<double>(6000), std::vector<double>(6000)};
  double y1 = 0, y2 = 0, x1 = 0;
  for (std::size_t t = 0; t < 6000; ++t) {
    d.r[t] = (t ? d.r[t - 1] : 0.0) + step[t];
    const double x = d.r[t];
    const double y = 0.05 * (x - x1) - a1 * y1 - a2 * y2;  // a band-pass peaked at hz
    x1 = x, y2 = y1, y1 = y;
    d.w[t] = y + 0.1 * noise[t];
  }
  return d;
}

TEST(ResidualPeak, FindsTheModeThatRDrivesWithinOneBin) {
  const double Ts = 5e-4;
  const Driven d = driven(60.0, Ts, 7);
  const ResidualPeak p = residual_peak(d.w, d.r, Ts);
  ASSERT_TRUE(p.found);
  EXPECT_NEAR(p.frequency, 60.0, 1.0 / (512 * Ts));  // one bin of the 512-sample segments
  EXPECT_GT(p.coherence, 0.5);
  // Without Ts: cycles per sample.
  EXPECT_NEAR(residual_peak(d.w, d.r, 0.0).frequency, 60.0 * Ts, 1.0 / 512);
}

TEST(ResidualPeak, AResidualThatRDoesNotDriveHasNoFrequency) {
  // Coherence of independent signals over ~22 half-overlapping segments stays far below 0.5.
  const Driven d = driven(60.0, 5e-4, 11);
  const ResidualPeak p = residual_peak(white(6000, 99), d.r, 5e-4);
  EXPECT_FALSE(p.found);
  EXPECT_NE(residual_advice(p, 5e-4).find("no frequency where r explains the residual"),
            std::string::npos);
}

TEST(ResidualPeak, TooShortFindsNothing) {
  EXPECT_FALSE(residual_peak(std::vector<double>(5, 1.0), std::vector<double>(5, 1.0), 1e-3).found);
}

TEST(ResidualAdvice, NamesTheFrequencyAndTheRationalBasis) {
  ResidualPeak p;
  p.found = true;
  p.frequency = 60.2;
  p.coherence = 0.9;
  const std::string a = residual_advice(p, 5e-4);
  EXPECT_EQ(a.rfind("the residual is correlated with r near 60.2 Hz", 0), 0u) << a;
  EXPECT_NE(a.find("the stage may need a rational basis ([basis] denominator)"), std::string::npos);
  EXPECT_NE(a.find("next differences"), std::string::npos);
  EXPECT_NE(residual_advice(p, 0.0).find("near 60.2 cycles per sample"), std::string::npos);
}

Basis ajs(double Ts) { return Basis({acceleration_basis(Ts), jerk_basis(Ts), snap_basis(Ts)}); }

TEST(BasisSampleTime, IsWhatTheDifferencesCarry) {
  EXPECT_NEAR(basis_sample_time(ajs(5e-4)), 5e-4, 1e-18);
  EXPECT_NEAR(basis_sample_time(Basis({velocity_basis(2.5e-4)})), 2.5e-4, 1e-18);
  // A FIR of one's own carries no Ts: the advice names cycles per sample then.
  EXPECT_EQ(basis_sample_time(Basis({{"w", Polynomial({1.0, 0.5})}})), 0.0);
}

TEST(UnstableLoopFilterAdvice, OppositeSignsOfMassAndSnapPointToARationalBasis) {
  const std::string a =
      unstable_loop_filter_advice(ajs(5e-4), Eigen::Vector3d(21.98, -3.6e-5, -8.29e-5), 1.3512);
  EXPECT_NE(a.find("with a pole at |z| = 1.351"), std::string::npos) << a;
  EXPECT_NE(a.find("theta_s = -8.29e-05 has the sign opposite to theta_a = 21.98"),
            std::string::npos)
      << a;
  EXPECT_NE(a.find("It may need a rational basis ([basis] denominator"), std::string::npos);
  EXPECT_NE(a.find("leaving psi_s out"), std::string::npos);
  // The basis' order is by the length of psi, not by its place in the list.
  const Basis sa({snap_basis(5e-4), acceleration_basis(5e-4)});
  EXPECT_NE(unstable_loop_filter_advice(sa, Eigen::Vector2d(-8.29e-5, 21.98), 1.35)
                .find("theta_s = -8.29e-05 has the sign opposite to theta_a"),
            std::string::npos);
}

TEST(UnstableLoopFilterAdvice, SignsThatAgreeGetTheGeneralAdvice) {
  const std::string a =
      unstable_loop_filter_advice(ajs(5e-4), Eigen::Vector3d(22.0, 0.0, 3e-5), 1.02);
  EXPECT_EQ(a.find("rational"), std::string::npos) << a;
  EXPECT_NE(a.find("start nearer ([tuning] theta_init)"), std::string::npos);
  // A theta of the wrong size (a bad message) gets only the first sentence.
  EXPECT_EQ(unstable_loop_filter_advice(ajs(5e-4), Eigen::Vector2d(1, 2), 1.1).find("theta_"),
            std::string::npos);
}

TEST(UnstableLoopFilterAdvice, ARationalBasisGetsItsOwnWords) {
  const double Ts = 5e-4;
  const Basis b({acceleration_basis(Ts), jerk_basis(Ts), snap_basis(Ts)},
                {denominator_difference("d1", 1, Ts), denominator_difference("d2", 2, Ts)});
  Eigen::VectorXd theta(5);
  theta << 21.98, 0.0, -8.29e-5, 0.0, 0.0;
  const std::string a = unstable_loop_filter_advice(b, theta, 1.2);
  EXPECT_NE(a.find("With a rational basis this theta is far from the stage's inverse"),
            std::string::npos)
      << a;
  EXPECT_EQ(a.find("has the sign opposite"), std::string::npos) << a;
}

TEST(UnstableLoopFilterAdvice, IsPartOfTheRefusal) {
  RigConfig c = paper_setup();
  c.basis = ajs(c.Ts);
  const LoopModel m{c.feedback, c.basis, std::nullopt};
  try {
    inverse_loop_filter(m, Eigen::Vector3d(21.9840828, -3.60866851e-05, -8.29190038e-05));
    FAIL() << "the filter is unstable";
  } catch (const UnstableFilterError& e) {
    const std::string w = e.what();
    EXPECT_NEAR(e.max_pole_magnitude(), 1.3512, 1e-4);
    EXPECT_NE(w.find("largest pole magnitude 1.351"), std::string::npos) << w;
    EXPECT_NE(w.find("rational basis"), std::string::npos) << w;
  }
}

// Issue 25's stage: a task with theta_init, then prop's update.
RigConfig issue_stage(const std::vector<std::string>& overrides = {}) {
  return load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/examples/two_mass/issue25_stage.toml",
                         overrides);
}

Update prop_update(const RigConfig& c) {
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  TaskData d;
  run_task(ctrl, plant, c.theta_init, 0, 0, d);
  EstimatorConfig est = c.estimator;
  est.method = Method::kProposed;
  return estimate_update(loop_model(c), est, d);
}

TEST(IssueTwoMassStage, PropsRefusalNamesThePoleAndTheRationalBasis) {
  try {
    prop_update(issue_stage());
    FAIL() << "prop's bootstrap reaches an unstable (Cfb + Cff(theta))^-1";
  } catch (const UnstableFilterError& e) {
    const std::string w = e.what();
    EXPECT_NEAR(e.max_pole_magnitude(), 1.351, 0.01) << w;
    EXPECT_NE(w.find("has the sign opposite to theta_a"), std::string::npos) << w;
    EXPECT_NE(w.find("It may need a rational basis"), std::string::npos) << w;
  }
}

TEST(IssueTwoMassStage, WithoutSnapTheWarningNamesTheFrequencyOfTheMissedError) {
  const Update u = prop_update(issue_stage(
      {"basis.functions=[{name=\"a\",difference=2},"
       "{name=\"j\",difference=3}]",
       "plant.theta0=[22.0,0.0]", "tuning.theta_init=[20.0,0.0]", "limits.min_step=[1.0,1e-4]"}));
  bool named = false;
  for (const std::string& w : u.warnings) {
    const auto at = w.find("the residual is correlated with r near ");
    if (w.find("residual correlated with r:") == std::string::npos || at == std::string::npos)
      continue;
    const double hz =
        std::stod(w.substr(at + std::string("the residual is correlated with r near ").size()));
    // The stage's modes: anti-resonance 60 Hz, resonance 81.2 Hz (one 3.9 Hz bin either side).
    EXPECT_GT(hz, 56.0) << w;
    EXPECT_LT(hz, 85.0) << w;
    EXPECT_NE(w.find("the stage may need a rational basis"), std::string::npos) << w;
    named = true;
  }
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace ffrig
