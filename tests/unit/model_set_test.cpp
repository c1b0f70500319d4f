// Model-set diagnostics (residual_diagnostics.hpp), the noise-colour covariance
// (robust_covariance.hpp; its AR model alone: robust_covariance_test.cpp) and the bootstrap's
// stopping rule on plants in and outside the model set and under white and coloured noise.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ffrig/batched_estimator.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/residual_diagnostics.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/robust_covariance.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

constexpr double kPi = 3.14159265358979323846;

TaskData run(const RigConfig& c, const Eigen::VectorXd& theta, std::uint64_t realization) {
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  TaskData d;
  run_task(ctrl, plant, theta, 0, realization, d);
  return d;
}

Update update(const RigConfig& c, Method m, const Eigen::VectorXd& theta,
              std::uint64_t realization) {
  EstimatorConfig est = c.estimator;
  est.method = m;
  return estimate_update(loop_model(c), est, run(c, theta, realization));
}

bool has(const Update& u, const std::string& what) {
  for (const auto& w : u.warnings)
    if (w.find(what) != std::string::npos) return true;
  return false;
}
bool model_set_warning(const Update& u) { return has(u, "model set:"); }

// The paper's loop with the exact plant times a lightly damped resonance (DC gain 1), or with
// one more sample of delay: both outside the model set.
RigConfig resonant(double hz, double zeta) {
  RigConfig c = paper_setup();
  const double w = 2 * kPi * hz, rad = std::exp(-zeta * w * c.Ts);
  const double wd = w * std::sqrt(1 - zeta * zeta) * c.Ts;
  const Polynomial a({1.0, -2 * rad * std::cos(wd), rad * rad});
  const double gain = 1.0 - 2 * rad * std::cos(wd) + rad * rad;  // A(1)
  c.plant_form = PlantForm::kCustom;
  c.custom_plant = exact_plant(c.basis, c.theta0).series(TransferFunction(Polynomial({gain}), a));
  return c;
}
RigConfig delayed() {
  RigConfig c = paper_setup();
  c.plant_form = PlantForm::kCustom;
  c.custom_plant =
      exact_plant(c.basis, c.theta0).series(TransferFunction(Polynomial({0.0, 1.0}), {1.0}));
  return c;
}

// --- The bootstrap's stopping rule ---------------------------------------------------------

TEST(BootstrapRule, StepsAreMeasuredAgainstTheLargerOfThetaAndItsStd) {
  const Eigen::Vector2d theta(22.0, 0.0), prev(0.0, 1e-7), next(1e-9, 2e-7), sd(1e-5, 1e-6);
  // |1e-9| / 22 and |1e-7| / max(|2e-7|, 1e3 x 1e-6) = 1e-4.
  EXPECT_DOUBLE_EQ(bootstrap_change(theta, prev, next, sd), 1e-7 / 1e-3);
  // Where |theta| > 1e3 std (the paper's setup) the rule is the relative one.
  EXPECT_DOUBLE_EQ(bootstrap_change(theta, prev, next, Eigen::Vector2d(1e-5, 1e-12)), 1e-7 / 2e-7);
}

TEST(BootstrapRule, SettlesForAParameterWhoseValueIsZero) {
  // theta0_s = 0: theta_s^{j+1} is pure noise, its relative steps never reach 1e-10.
  RigConfig c = paper_setup();
  c.theta0 = Eigen::Vector2d(22.0, 0.0);
  for (std::uint64_t l = 0; l < 3; ++l) {
    const Update u = update(c, Method::kProposed, c.theta0, l);
    EXPECT_TRUE(u.bootstrap_converged) << l;
    EXPECT_LT(u.bootstrap_steps, c.estimator.bootstrap_max_steps) << l;
    EXPECT_FALSE(has(u, "did not settle")) << l << (u.warnings.empty() ? "" : u.warnings[0]);
  }
}

// --- Residual diagnostics on plants in and outside the model set ---------------------------

// The model-set alarm at level 0.01 (its three tests at 0.01 / 3 each): at most 1 % false alarms
// on a plant in the model set, at the first update and converged alike (issue 31; the full
// calibration is tests/study/alarm_calibration_test.cpp). Of 2 x 24 exact-plant updates at most
// 2 alarm: P(Bin(48, 0.01) >= 3) = 0.013 at the worst-case rate (the seeds fix the outcome; the
// bound says the outcome is not a lucky one).
TEST(ModelSetDiagnostics, TheExactPlantRaisesNoWarningAtTheStatedRate) {
  const RigConfig c = paper_setup();
  int alarms = 0, updates = 0;
  for (Method m : {Method::kMethod1, Method::kProposed})
    for (std::uint64_t l = 0; l < 12; ++l)
      for (const Eigen::VectorXd& theta : {c.theta_init, c.theta0}) {
        const Update u = update(c, m, theta, l);
        ASSERT_TRUE(u.diagnostics.computed);
        alarms += model_set_warning(u);
        ++updates;
        // The whitened residual is eps: its RMS is lambda within 4 x 1 / sqrt(2 N).
        EXPECT_NEAR(u.diagnostics.residual_rms / c.noise.lambda, 1.0,
                    4 / std::sqrt(2.0 * static_cast<double>(c.samples)));
      }
  EXPECT_EQ(updates, 48);
  EXPECT_LE(alarms, 2);
}

TEST(ModelSetDiagnostics, AResonanceRaisesThemWithNumbers) {
  const RigConfig c = resonant(300.0, 0.02);
  for (Method m : {Method::kMethod1, Method::kProposed})
    for (std::uint64_t l = 0; l < 4; ++l) {
      const Update u = update(c, m, c.theta_init, l);
      EXPECT_TRUE(model_set_warning(u)) << method_name(m) << " " << l;
      // Every model-set warning carries its numbers: a statistic against its bound, the residual
      // level against the expected one, or (m1 here: theta_s^{j+1} < 0) the unstable loop
      // filter at theta^{j+1} with its pole, for which the model set predicts nothing.
      EXPECT_TRUE(has(u, " > ") || has(u, "x the expected noise level") ||
                  has(u, "no residual analysis"))
          << method_name(m) << l << ": " << (u.warnings.empty() ? "" : u.warnings[0]);
    }
}

TEST(ModelSetDiagnostics, AnExtraDelayRaisesThem) {
  const RigConfig c = delayed();
  for (Method m : {Method::kMethod1, Method::kProposed})
    for (std::uint64_t l = 0; l < 4; ++l) {
      const Update u = update(c, m, c.theta_init, l);
      EXPECT_TRUE(model_set_warning(u)) << method_name(m) << " " << l;
      EXPECT_GT(u.diagnostics.residual_rms, 1.5 * c.noise.lambda) << l;
    }
}

TEST(ModelSetDiagnostics, InstrumentsDisagreeingBeyondTheirIntervalsAreFlagged) {
  // By hand: |20.3 - 20.0| / sqrt(0.01^2 + 0.01^2) = 21.2 > z_{1 - 0.01 / 4} = 2.81.
  const Disagreement d = instruments_disagree(Eigen::Vector2d(20.3, 5.0), Eigen::Vector2d(0.01, 1),
                                              Eigen::Vector2d(20.0, 5.0), Eigen::Vector2d(0.01, 1));
  EXPECT_TRUE(d.disagree);
  EXPECT_EQ(d.parameter, 0);
  EXPECT_NEAR(d.statistic, 0.3 / std::sqrt(2e-4), 1e-9);
  EXPECT_NEAR(d.bound, 2.807, 1e-3);
  EXPECT_FALSE(instruments_disagree(Eigen::Vector2d(20.01, 5.0), Eigen::Vector2d(0.01, 1),
                                    Eigen::Vector2d(20.0, 5.0), Eigen::Vector2d(0.01, 1))
                   .disagree);
}

// --- Coverage of the data-based 95 % intervals ---------------------------------------------

// Coverage of theta0 by theta^{j+1} -+ 1.96 std over `m` realizations of one `prop` update from
// theta_init, per parameter.
Eigen::Vector2d coverage(const RigConfig& c, Method method, int m) {
  Eigen::Vector2d hits = Eigen::Vector2d::Zero();
  for (int l = 0; l < m; ++l) {
    const Update u = update(c, method, c.theta_init, static_cast<std::uint64_t>(l));
    for (int i = 0; i < 2; ++i)
      hits[i] += (u.ci95_low[i] <= c.theta0[i] && c.theta0[i] <= u.ci95_high[i]) ? 1.0 : 0.0;
  }
  return hits / m;
}

// Binomial sampling error of a coverage over m = 150 realizations: sqrt(0.95 0.05 / 150) =
// 0.0178; 3.5 of it (two parameters, two noise models: 4 checks at ~5e-4 each).
constexpr int kCoverageRealizations = 150;
const double kCoverageTolerance = 3.5 * std::sqrt(0.95 * 0.05 / kCoverageRealizations);

TEST(Coverage, WhiteNoiseIntervalsHoldTheirLevel) {
  RigConfig c = paper_setup();
  c.noise.model = NoiseModel::kWhite;
  c.estimator.noise_model = c.noise.model;  // as the config file states it
  c.estimator.diagnostics.enabled = false;
  const Eigen::Vector2d cov = coverage(c, Method::kProposed, kCoverageRealizations);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(cov[i], 0.95, kCoverageTolerance) << i;
}

TEST(Coverage, ThePapersNoiseIntervalsHoldTheirLevel) {
  RigConfig c = paper_setup();
  c.estimator.diagnostics.enabled = false;
  const Eigen::Vector2d cov = coverage(c, Method::kProposed, kCoverageRealizations);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(cov[i], 0.95, kCoverageTolerance) << i;
}

// --- Converged updates on the issue's own stage (examples/own_stage/stage.toml) -------------
//
// A 5 kg mass with viscous friction, v/a/j basis, theta0 = [20, 5, 0]. Per realization: one
// `prop` update from theta_init, then the second update from its theta^1 (converged: the
// intervals the issue found 1.2-1.35x too wide under white v) on a task with fresh noise.
// Two checks per parameter over m realizations:
//   - coverage of theta0 by the 95 % interval: binomial, sd sqrt(0.95 0.05 / m);
//   - calibration: the mean over realizations of ((theta^2 - theta0) / std)^2, 1 for a correct
//     std, sd sqrt(2 / m) (chi^2_1 / m); intervals 1.27x too wide give 0.62.
// Both within 3.5 sd (12 checks of two noise models at ~5e-4 each).
struct Calibration {
  Eigen::VectorXd coverage, mean_square;
};

RigConfig own_stage(const std::vector<std::string>& overrides = {}) {
  return load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/examples/own_stage/stage.toml",
                         overrides);
}

Calibration converged_calibration(const RigConfig& c, int m) {
  const LoopModel model = loop_model(c);
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  const auto n = c.theta0.size();
  Calibration out{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  TaskData d;
  for (int l = 0; l < m; ++l) {
    const auto realization = static_cast<std::uint64_t>(l);
    run_task(ctrl, plant, c.theta_init, 0, realization, d);
    const Update first = estimate_update(model, c.estimator, d);
    run_task(ctrl, plant, first.theta_next, 1, realization, d);
    const Update u = estimate_update(model, c.estimator, d);
    for (Eigen::Index i = 0; i < n; ++i) {
      out.coverage[i] += (u.ci95_low[i] <= c.theta0[i] && c.theta0[i] <= u.ci95_high[i]) ? 1 : 0;
      const double z = (u.theta_next[i] - c.theta0[i]) / u.std[i];
      out.mean_square[i] += z * z;
    }
  }
  out.coverage /= m;
  out.mean_square /= m;
  return out;
}

constexpr int kConvergedRealizations = 300;

void expect_calibrated(const RigConfig& c) {
  const int m = kConvergedRealizations;
  const double coverage_tol = 3.5 * std::sqrt(0.95 * 0.05 / m);  // 0.044
  const double square_tol = 3.5 * std::sqrt(2.0 / m);            // 0.286
  const Calibration k = converged_calibration(c, m);
  for (Eigen::Index i = 0; i < k.coverage.size(); ++i) {
    EXPECT_NEAR(k.coverage[i], 0.95, coverage_tol) << c.basis.names()[i];
    EXPECT_NEAR(k.mean_square[i], 1.0, square_tol) << c.basis.names()[i];
  }
}

TEST(Coverage, OwnStageWhiteNoiseConvergedIntervalsHoldTheirLevel) {
  const RigConfig c = own_stage();
  ASSERT_EQ(c.noise.model, NoiseModel::kWhite);
  ASSERT_EQ(c.estimator.noise_model, NoiseModel::kWhite);
  expect_calibrated(c);
}

TEST(Coverage, OwnStageColouredNoiseConvergedIntervalsHoldTheirLevel) {
  // v = H eps, H = (1 + 0.5 q^-1) / (1 - 0.9 q^-1): low-pass coloured noise.
  const RigConfig c =
      own_stage({"noise.model=\"coloured\"", "noise.h_num=[1.0, 0.5]", "noise.h_den=[1.0, -0.9]"});
  ASSERT_EQ(c.estimator.noise_model, NoiseModel::kColoured);
  expect_calibrated(c);
}

TEST(Coverage, FastPathGivesTheReferencesCovarianceUnderTheStatedColour) {
  const std::vector<std::string> coloured{"noise.model=\"coloured\"", "noise.h_num=[1.0, 0.5]",
                                          "noise.h_den=[1.0, -0.9]"};
  for (const std::vector<std::string>& model : {std::vector<std::string>{}, coloured}) {
    const RigConfig c = own_stage(model);
    EstimatorCache cache;
    for (Method m : {Method::kMethod1, Method::kProposed}) {
      EstimatorConfig est = c.estimator;
      est.method = m;
      const TaskData d = run(c, c.theta_init, 0);
      const Update ref = estimate_update(loop_model(c), est, d);
      const Update fast = estimate_update_fast(loop_model(c), est, d, nullptr, cache);
      EXPECT_EQ(fast.covariance, ref.covariance) << model.size() << " " << method_name(m);
      EXPECT_EQ(fast.warnings, ref.warnings) << model.size() << " " << method_name(m);
    }
  }
}

TEST(Coverage, FastPathGivesTheReferencesNoiseOrderAndCovariance) {
  RigConfig c = paper_setup();
  c.noise.model = NoiseModel::kWhite;
  EstimatorCache cache;
  for (Method m : {Method::kMethod1, Method::kProposed, Method::kLeastSquares}) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    const TaskData d = run(c, c.theta_init, 0);
    const Update ref = estimate_update(loop_model(c), est, d);
    const Update fast = estimate_update_fast(loop_model(c), est, d, nullptr, cache);
    EXPECT_GT(ref.noise_order, 0) << method_name(m);  // white v: S colours it
    EXPECT_EQ(fast.noise_order, ref.noise_order);
    EXPECT_EQ(fast.covariance, ref.covariance) << method_name(m);
    EXPECT_EQ(fast.warnings, ref.warnings) << method_name(m);
  }
}

}  // namespace
}  // namespace ffrig
