// Rational entries Cff_ab = B/A in a multi-axis stage: one axis given as a multi-axis config is
// the one-axis rational engine bit for bit; without noise every instrument recovers an exact
// rational theta0 of the coupled two-axis stage (mimo_rational_setup.hpp); the loop applies
// each rational entry as a filter with state, without a heap call; the guard refuses an
// entry whose A(theta) is unstable, naming the axis, the entry and the pole.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/mimo_estimator.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/mimo_session.hpp"
#include "ffrig/session.hpp"
#include "mimo_rational_setup.hpp"

namespace ffrig {
namespace {

const std::string kOneAxisRational =
    std::string(FFRIG_SOURCE_DIR) + "/tests/gantry/one_axis_rational.toml";
const std::string kTwoMassGantry =
    std::string(FFRIG_SOURCE_DIR) + "/tests/gantry/two_mass_gantry.toml";

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

double max_relative_error(const Eigen::VectorXd& theta, const Eigen::VectorXd& theta0) {
  return (theta - theta0).cwiseQuotient(theta0).cwiseAbs().maxCoeff();
}

EstimatorConfig noise_free(Method m) {
  EstimatorConfig c;
  c.method = m;
  c.noise_model = NoiseModel::kNone;
  return c;
}

TEST(MimoRational, OneAxisConfigIsTheOneAxisRationalSessionBitForBit) {
  for (const char* method : {"prop", "m1", "m2", "opt", "ls"}) {
    RigConfig one = load_rig_config(kOneAxisRational);
    one.estimator.method = parse_method(method);
    MimoSession mimo(one);
    InProcessSession siso(single_axis_config(one));
    for (int j = 0; j < 4; ++j) {
      const MimoTaskOutcome a = mimo.run_next_task();
      const TaskOutcome b = siso.run_next_task();
      ASSERT_TRUE(same_bits(a.theta, b.theta)) << method << " task " << j;
      EXPECT_EQ(a.error[0].rms, b.error.rms) << method << " task " << j;
      ASSERT_EQ(a.update.has_value(), b.update.has_value()) << method << " task " << j;
      if (a.update) {
        EXPECT_TRUE(same_bits(a.update->update.theta_next, b.update->theta_next)) << method;
        EXPECT_TRUE(same_bits(a.update->update.std, b.update->std)) << method;
        EXPECT_EQ(a.decisions[0].accepted, b.decision.accepted) << method;
        EXPECT_EQ(a.decisions[0].reason, b.decision.reason) << method;
      }
      EXPECT_TRUE(same_bits(a.theta_after, b.theta_after)) << method << " task " << j;
    }
  }
}

TEST(MimoRational, NoiseFreeEveryInstrumentRecoversAnExactRationalTheta0) {
  for (bool coupling_x : {false, true}) {
    const test::RationalStage s = test::rational_stage(coupling_x);
    for (Method m : {Method::kLeastSquares, Method::kMethod1, Method::kMethod2, Method::kProposed,
                     Method::kOptimal}) {
      // From the rigid-body theta_init (A = 1), measured: the first update 3.3e-12-1.4e-11 off
      // (m1 2.8e-11 alone in its row, 1.3e-10 beside the coupling entry x <- y, where Newton's
      // iteration solves the row's bilinear relation within the task), the one-axis estimator's
      // accuracy: each column is one delta-operator filter in long double on the measured
      // signals (mimo_rational_columns.hpp). Formed in double, in q^-1, step by step, it was
      // 8.3e-9 (1.0e-7 beside x <- y; m1 3.4e-7 and 1.2e-5). m1's Psi r correlates weakest with
      // the regressor and multiplies the data's own rounding by ~10.
      const double first_bound = 1e-9;
      Eigen::VectorXd theta = s.theta_init;
      double error = 0.0;
      for (int update = 0; update < 3; ++update) {
        const MimoTaskData t = test::rational_task(s, theta, 2 * update, 0, false);
        const MimoTaskData t2 = test::rational_task(s, theta, 2 * update + 1, 0, false);
        theta = estimate_mimo_update(s.model, noise_free(m), t, &t2).update.theta_next;
        error = max_relative_error(theta, s.theta0);
        std::printf("coupling_x %d %s update %d: %.3g\n", coupling_x, method_name(m), update + 1,
                    error);
        if (update == 0) {
          EXPECT_LT(error, first_bound) << method_name(m) << " coupling_x " << coupling_x;
        }
      }
      // Measured 6.9e-12-4.8e-11 after the third update, every instrument.
      EXPECT_LT(error, 1e-10) << method_name(m) << " coupling_x " << coupling_x;
    }
  }
}

TEST(MimoRational, TheGuardRefusesAnEntryWhoseAIsUnstable) {
  // A(theta) of x <- x with a root outside the unit circle: axis x refuses its update, naming
  // the axis, the entry and the pole's magnitude; axis y, whose entries are fine, applies its own.
  const test::RationalStage s = test::rational_stage();
  const std::vector<std::string> names = s.model.cff.names(s.model.axis_names);
  Eigen::VectorXd proposed = 1.01 * s.theta0;
  proposed[4] = -proposed[4];
  const std::vector<UpdateDecision> d =
      check_mimo_update(s.model.cff, UpdateLimits{}, s.theta0, proposed, names);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_FALSE(d[0].accepted);
  EXPECT_NE(d[0].reason.find("axis x, Cff entry [x,x]: Cff(theta) = B/A is unstable: A(theta) "
                             "has a root of magnitude 2.303375 (>= 1)"),
            std::string::npos)
      << d[0].reason;
  EXPECT_TRUE(d[1].accepted) << d[1].reason;
  const Eigen::VectorXd after = apply_axis_decisions(s.model.cff, s.theta0, proposed, d);
  EXPECT_EQ(after.head(6), s.theta0.head(6));
  EXPECT_EQ(after.tail(3), proposed.tail(3));
}

TEST(MimoRational, TheTwoMassGantryConvergesToLambdaOnEveryAxis) {
  // ffrig-session's engine on the coupled stage with a rational entry: every axis's last task
  // within 1.25 lambda, theta near theta0.
  RigConfig c = load_rig_config(kTwoMassGantry);
  c.tasks = 4;
  MimoSession s(c);
  MimoTaskOutcome t;
  for (int j = 0; j < 4; ++j) {
    t = s.run_next_task();
    std::printf("task %d: rms x %.4g y %.4g applied %d\n", j, t.error[0].rms, t.error[1].rms,
                t.applied());
    for (const UpdateDecision& d : t.decisions)
      if (!d.accepted) std::printf("  %s\n", d.reason.c_str());
    if (!t.estimator_error.empty()) std::printf("  %s\n", t.estimator_error.c_str());
  }
  for (std::size_t a = 0; a < 2; ++a)
    EXPECT_LT(t.error[a].rms / c.mimo->axes[a].lambda, 1.25) << c.mimo->axes[a].name;
  const Eigen::VectorXd rel = (s.theta() - s.theta0()).cwiseQuotient(s.theta0());
  std::printf("max relative theta error %.3g\n", rel.cwiseAbs().maxCoeff());
  EXPECT_LT(rel.cwiseAbs().maxCoeff(), 0.05);
}

TEST(MimoRational, AMultiAxisConfigTakesARationalEntry) {
  // The one-axis file's entry with a second, rigid axis y: read, its theta stacked numerator
  // first, the exact stage built in long double for the plant.
  RigConfig c = load_rig_config(kOneAxisRational);
  ASSERT_TRUE(c.mimo);
  EXPECT_TRUE(mimo_cff(*c.mimo).rational());
  EXPECT_EQ(mimo_extended_plant(*c.mimo).size(), 1u);
}

}  // namespace
}  // namespace ffrig
