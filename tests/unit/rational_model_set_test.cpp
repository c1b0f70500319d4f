// The model-set tests of a rational basis (rational_model_set.hpp) on the two-mass stage of
// two_mass_setup.hpp, exactly in the model set: the residual whitened with the rational filters
// is eps (white, at lambda) and the alarm fires at most at its stated rate; outside the model
// set (one more sample of delay) it fires, with its numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ffrig/estimator.hpp"
#include "ffrig/rational_model_set.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

Update update(const RigConfig& c, Method m, const Eigen::VectorXd& theta,
              std::uint64_t realization) {
  EstimatorConfig est = c.estimator;
  est.method = m;
  return estimate_update(loop_model(c), est, test::paper_task(c, theta, 0, realization));
}

bool model_set_warning(const Update& u) {
  for (const auto& w : u.warnings)
    if (w.find("model set:") != std::string::npos) return true;
  return false;
}

// The whitened residual is eps: its RMS is lambda within 4 x its sampling error 1 / sqrt(2 N).
void expect_rms_is_lambda(const RigConfig& c, const Update& u, const std::string& what) {
  ASSERT_TRUE(u.diagnostics.computed) << what;
  EXPECT_NEAR(u.diagnostics.residual_rms / c.noise.lambda, 1.0,
              4 / std::sqrt(2.0 * static_cast<double>(c.samples)))
      << what;
}

// The alarm at level 0.01 (its three tests at 0.01 / 3 each), at the first update (from the
// rigid-body theta_init, where the task's residual is coloured by (Nc A0 + Dc B0) / (Nc A^j +
// Dc B^j) and only the rational whitening makes it white) and at an update from theta0. Of
// 2 x 24 exact-stage updates at most 2 alarm: P(Bin(48, 0.01) >= 3) = 0.013 at the stated rate
// (the seeds fix the outcome; the bound says it is not a lucky one). Measured over 240 such
// updates (60 seeds): no alarm, residual RMS / lambda 1.0004 +- 0.0084 (1 / sqrt(2 N) = 0.0091).
// With the projection's first pass alone (the reference-driven y_hat, u_hat), 2 of m1's 12 first
// updates alarmed (Ljung-Box p ~ 1e-100): the noise-driven part of y times m1's error in A.
TEST(RationalModelSet, TheExactStageAlarmsAtMostAtTheStatedRate) {
  const RigConfig c = test::two_mass_setup();
  int alarms = 0, updates = 0;
  for (std::uint64_t l = 0; l < 12; ++l)
    for (Method m : {Method::kMethod1, Method::kProposed})
      for (const Eigen::VectorXd& theta : {c.theta_init, c.theta0}) {
        const Update u = update(c, m, theta, l);
        expect_rms_is_lambda(c, u, std::string(method_name(m)) + " " + std::to_string(l));
        alarms += model_set_warning(u);
        ++updates;
      }
  EXPECT_EQ(updates, 48);
  EXPECT_LE(alarms, 2);
}

// White v (y = P u + v): the whitening is 1 / (H B1) on A1 u - B1 y, and the residual is v.
TEST(RationalModelSet, WhiteMeasurementNoiseIsWhitenedToItsLevel) {
  RigConfig c = test::two_mass_setup();
  c.noise.model = NoiseModel::kWhite;
  c.estimator.noise_model = c.noise.model;  // as the config file states it
  for (std::uint64_t l = 0; l < 2; ++l) {
    const Update u = update(c, Method::kProposed, c.theta0, l);
    expect_rms_is_lambda(c, u, std::to_string(l));
    EXPECT_FALSE(model_set_warning(u)) << (u.warnings.empty() ? "" : u.warnings[0]);
  }
}

TEST(RationalModelSet, AnExtraDelayRaisesTheAlarmWithItsNumbers) {
  RigConfig c = test::two_mass_setup();
  c.plant_form = PlantForm::kCustom;
  c.custom_plant =
      exact_plant(c.basis, c.theta0).series(TransferFunction(Polynomial({0.0, 1.0}), {1.0}));
  for (std::uint64_t l = 0; l < 2; ++l) {
    const Update u = update(c, Method::kProposed, c.theta0, l);
    EXPECT_TRUE(model_set_warning(u)) << l;
    EXPECT_GT(u.diagnostics.residual_rms, 1.5 * c.noise.lambda) << l;
  }
}

TEST(RationalModelSet, DiagnosticsOffComputesNothing) {
  RigConfig c = test::two_mass_setup();
  c.estimator.diagnostics.enabled = false;
  const Update u = update(c, Method::kMethod1, c.theta0, 0);
  EXPECT_FALSE(u.diagnostics.computed);
  EXPECT_FALSE(model_set_warning(u));
}

}  // namespace
}  // namespace ffrig
