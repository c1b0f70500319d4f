// The in-process session on the rational two-mass example (examples/two_mass/stage.toml): what
// the guard and prop's bootstrap do where an estimate lands far from the stage's inverse.
#include <gtest/gtest.h>

#include <string>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/feedforward_guard.hpp"
#include "ffrig/session.hpp"

namespace ffrig {
namespace {

RigConfig example(const std::vector<std::string>& overrides = {}) {
  return load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/examples/two_mass/stage.toml",
                         overrides);
}

TEST(RationalSessionGuard, PropsBootstrapStepsBackFromAnUnstableLoopFilter) {
  // Task 6 of seed 1: m1's first solve, where the bootstrap starts, lands at a theta_b whose
  // (Cfb + Cff(theta_b))^-1 has a pole at |z| = 1.005 (theta_j, theta_d1 < 0); the update failed
  // ("no update: filter (Cfb + Cff(theta))^-1 ... is unstable") before the step was halved back
  // towards theta^j. Every one of the 8 updates is computed, and the last is near theta0.
  const RigConfig c = example();
  InProcessSession s(c);
  TaskOutcome t;
  for (int task = 0; task < 8; ++task) {
    t = s.run_next_task();
    EXPECT_TRUE(t.update.has_value()) << "task " << task << ": " << t.estimator_error;
    EXPECT_TRUE(t.decision.accepted) << "task " << task << ": " << t.decision.reason;
  }
  ASSERT_TRUE(t.update);
  for (Eigen::Index i = 0; i < c.theta0.size(); ++i)
    EXPECT_LT(std::abs(t.theta_after[i] - c.theta0[i]), 4.0 * t.update->std[i]) << i;
}

TEST(RationalSessionGuard, PropsBootstrapAtItsRoundingFloorHasSettled) {
  // Seeds 4, 5 and 9 of the example's demo: an update whose bootstrap ran its 30 steps, its last
  // steps 1.6e-10 to 2e-9 (relative), above the tolerance of 1e-10: the rational bootstrap's
  // rounding floor, about a millionth of the std. It warned "did not settle" (about 26 updates
  // in 600, seeds 1-60, measured). Now settled (below 1e-3 std), without the warning; the
  // iterate used is the same.
  for (const char* seed : {"rig.seed=4", "rig.seed=5", "rig.seed=9"}) {
    const RigConfig c = example({seed});
    InProcessSession s(c);
    int capped = 0;
    for (int task = 0; task < 6; ++task) {
      const TaskOutcome t = s.run_next_task();
      ASSERT_TRUE(t.update.has_value()) << seed << " task " << task << ": " << t.estimator_error;
      if (t.update->bootstrap_steps == c.estimator.bootstrap_max_steps) ++capped;
      EXPECT_TRUE(t.update->bootstrap_converged) << seed << " task " << task;
      for (const std::string& w : t.update->warnings)
        EXPECT_EQ(w.find("did not settle"), std::string::npos) << seed << " task " << task << w;
    }
    EXPECT_GE(capped, 1) << seed << ": no update ran to the cap (the case is gone)";
  }
}

TEST(RationalSessionGuard, AThetaWithAnUnstableLoopFilterIsNeverApplied) {
  // m1 on the example from the 5 kg rigid body (A = 1, where m1's instrument is Psi r for both
  // parts), seed 1: its second update lands where (Cfb + Cff(theta))^-1 is unstable. Applied, such
  // a theta left the session there for good ("no update: filter (Cfb + Cff(theta))^-1 ... is
  // unstable"). Refused, the session stays at theta^j and every task can be estimated from; the
  // refusal names the pole. (From the example's own theta_init m1 keeps F^j in its instrument and
  // no update of seeds 1-40 lands there, measured.)
  const RigConfig c = example(
      {"tuning.method=\"m1\"", "rig.seed=1", "tuning.theta_init=[5.0, 0.0, 0.0, 0.0, 0.0]"});
  InProcessSession s(c);
  int refused_loop = 0;
  for (int task = 0; task < 6; ++task) {
    const TaskOutcome t = s.run_next_task();
    EXPECT_EQ(refused_feedforward(c.basis, c.feedback, t.theta_after), "") << "task " << task;
    EXPECT_TRUE(t.update.has_value()) << "task " << task << ": " << t.estimator_error;
    if (!t.decision.accepted &&
        t.decision.reason.find("no update could be computed from a task run with it") !=
            std::string::npos) {
      ++refused_loop;
      EXPECT_NE(t.decision.reason.find("largest pole magnitude"), std::string::npos);
      EXPECT_EQ(t.theta_after, t.theta);
    }
  }
  EXPECT_GE(refused_loop, 1);
}

TEST(RationalSessionGuard, ThetaInitWithAnUnstableLoopFilterIsAConfigError) {
  // theta0 with its snap coefficient negated: A(theta_init) is theta0's, stable, but
  // (Cfb + Cff(theta_init))^-1 is not, so not one update could be computed from the session's
  // tasks (each said "no update: filter ... is unstable"). The config names the key and the pole.
  const std::string init =
      "tuning.theta_init=[0.16970389621504559, 1.3504606972289248e-05, -1.7911041284609238e-07, "
      "2.7009213944578494e-06, 5.970347094869747e-08]";
  try {
    example({init});
    ADD_FAILURE() << "theta_init was accepted";
  } catch (const ConfigError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("theta_init: no update could be computed"), std::string::npos) << why;
    EXPECT_NE(why.find("largest pole magnitude"), std::string::npos) << why;
  }
  EXPECT_NO_THROW(example());  // the example's own data-sheet theta_init
}

}  // namespace
}  // namespace ffrig
