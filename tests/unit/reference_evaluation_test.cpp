#include "ffrig/reference_evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/ilc.hpp"

namespace ffrig {
namespace {

// The paper's setup on 2000-sample tasks, and a reference B unlike A: one shorter, slower move.
RigConfig setup() {
  RigConfig c = paper_setup();
  c.samples = 2000;
  return c;
}

ReferenceConfig other_reference() {
  ReferenceConfig b;
  b.moves = {0.04};
  b.v_max = 0.2;
  b.a_max = 4.0;
  b.j_max = 400.0;
  return b;
}

TEST(ReferenceEvaluation, FrozenTaskIsTheLoopObjectsTaskOnTheOtherReference) {
  const RigConfig c = setup();
  ReferenceEvaluator eval(c, other_reference());
  RigConfig b = c;
  b.reference = other_reference();
  FeedbackFeedforwardController controller(b.feedback, b.basis, reference_signal(b));
  PlantEmulator plant(true_plant(b), b.noise, b.feedback, b.seed);
  TaskData simulated;
  run_task(controller, plant, b.theta_init, 5, 2, simulated);
  const SignalSize direct = signal_size(simulated.e.data(), simulated.e.size());
  const FrozenTaskError frozen = eval.evaluate(b.theta_init, 2, 5);
  EXPECT_NEAR(frozen.with_noise.rms, direct.rms, 1e-9 * direct.rms);
  EXPECT_NEAR(frozen.with_noise.max_abs, direct.max_abs, 1e-9 * direct.max_abs);
  EXPECT_EQ(eval.reference(), reference_signal(b));
}

TEST(ReferenceEvaluation, Theta0RemovesTheReferenceInducedErrorOnAnyReference) {
  // The exact plant P = 1 / (Psi theta0): Cff(theta0) = P^-1 whatever r, so e_r = 0 on B too and
  // e = -eps (S H = 1): its rms is lambda to the sampling error 1/sqrt(2N) (3 sigma here).
  const RigConfig c = setup();
  ReferenceEvaluator eval(c, other_reference());
  const FrozenTaskError e = eval.evaluate(c.theta0, 0, 1);
  SignalSize free = signal_size(eval.free_error().data(), eval.free_error().size());
  EXPECT_LT(e.reference_induced.rms, 1e-9 * free.rms);
  EXPECT_NEAR(e.with_noise.rms, c.noise.lambda,
              3.0 * c.noise.lambda / std::sqrt(2.0 * static_cast<double>(c.samples)));
}

TEST(ReferenceEvaluation, FreeSignalEqualToCffRGivesTheThetaResult) {
  // f = Cff(theta) r is what the controller feeds forward: evaluate_signal(f) = evaluate(theta)
  // up to the transfer-function model's agreement with the loop objects (~1e-9 relative).
  const RigConfig c = setup();
  ReferenceEvaluator eval(c, other_reference());
  const Eigen::VectorXd f = basis_regressor(c.basis, eval.reference()) * c.theta_init;
  const FrozenTaskError a = eval.evaluate(c.theta_init, 1, 3);
  const FrozenTaskError b = eval.evaluate_signal(f, 1, 3);
  EXPECT_NEAR(b.reference_induced.rms, a.reference_induced.rms, 1e-7 * a.reference_induced.rms);
  EXPECT_NEAR(b.with_noise.rms, a.with_noise.rms, 1e-7 * a.with_noise.rms);
  EXPECT_THROW(eval.evaluate_signal(Eigen::VectorXd::Zero(5), 0, 0), LengthMismatchError);
}

TEST(ReferenceEvaluation, RefusesAReferenceLongerThanTheTask) {
  RigConfig c = setup();
  ReferenceConfig slow = other_reference();
  slow.moves = {0.5};  // 2.5 s at 0.2 m/s: longer than the 1 s task
  EXPECT_THROW(ReferenceEvaluator(c, slow), ConfigError);
}

}  // namespace
}  // namespace ffrig
