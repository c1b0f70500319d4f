#include "ffrig/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

double round_to(double v, int decimals) {
  const double s = std::pow(10.0, decimals);
  return std::round(v * s) / s;
}

TEST(Plant, ExactPlantIsTheInverseOfPsiTheta0) {
  const RigConfig c = paper_setup();
  const TransferFunction p = exact_plant(c.basis, c.theta0);
  const Polynomial f = c.basis.feedforward(c.theta0);
  ASSERT_EQ(p.num().size(), 1u);
  EXPECT_DOUBLE_EQ(p.num()[0], 1.0 / f[0]);
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(p.den()[i] * f[0], f[i], 1e-15 * f[0]);
  // Away from z = 1 (where both have a double root and evaluation cancels) P(z) F(z) = 1.
  for (double w : {0.1, 1.0, 3.0}) {
    const std::complex<double> z = std::polar(1.0, w);
    EXPECT_NEAR(std::abs(p.at(z) * f.at(z) - 1.0), 0.0, 1e-10) << w;
  }
}

TEST(Plant, ExactPlantMatchesThePapersPrintedCoefficients) {
  // b0 = 1.761e-9, A = 1 - 3.69q^-1 + 5.225q^-2 - 3.38q^-3 + 0.8451q^-4 (paper, Sect. VI).
  const RigConfig c = paper_setup();
  const TransferFunction p = exact_plant(c.basis, c.theta0);
  EXPECT_EQ(round_to(p.num()[0] * 1e9, 3), 1.761);
  EXPECT_EQ(round_to(p.den()[1], 2), -3.69);
  EXPECT_EQ(round_to(p.den()[2], 3), 5.225);
  EXPECT_EQ(round_to(p.den()[3], 2), -3.38);
  EXPECT_EQ(round_to(p.den()[4], 4), 0.8451);
}

TEST(Plant, ExactPlantHasADoublePoleAtOneAndTheRoundedOneDoesNot) {
  const RigConfig c = paper_setup();
  const PlantRealization exact = realize_with_integrators(exact_plant(c.basis, c.theta0));
  EXPECT_EQ(exact.integrators, 2);
  EXPECT_TRUE(exact.rest.is_stable());
  const TransferFunction rounded = paper_rounded_plant();
  EXPECT_NEAR(rounded.den().at_one(), 1e-4, 1e-12);
  EXPECT_EQ(realize_with_integrators(rounded).integrators, 0);
  int outside = 0;
  for (const auto& pole : rounded.poles()) outside += std::abs(pole) > 1.0;
  EXPECT_EQ(outside, 2);  // two roots just outside the unit circle
}

TEST(Plant, ClosedLoopWithThePapersCfbIsStableForBothForms) {
  const RigConfig c = paper_setup();
  EXPECT_TRUE(exact_plant(c.basis, c.theta0).feedback(c.feedback).is_stable());
  EXPECT_TRUE(paper_rounded_plant().feedback(c.feedback).is_stable());
  EXPECT_LT(exact_plant(c.basis, c.theta0).feedback(c.feedback).max_pole_magnitude(), 0.9999);
}

// Runs task 0 of the paper's loop with the given noise model.
TaskData run_paper_task(NoiseModel model, std::uint64_t seed = 1, std::int64_t task = 0) {
  RigConfig c = paper_setup();
  c.noise.model = model;
  c.seed = seed;
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  TaskData d;
  run_task(ctrl, plant, c.theta_init, task, 0, d);
  return d;
}

TEST(Plant, InverseSensitivityNoiseAddsExactlyEpsToTheServoError) {
  // With S H = 1: y = y_r + eps and e = e_r - eps. Check e - e_r against -eps sample by sample.
  RigConfig c = paper_setup();
  const TaskData clean = run_paper_task(NoiseModel::kNone);
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  ctrl.begin_task(c.theta_init);
  plant.begin_task(0);
  double worst = 0.0, sum2 = 0.0;
  for (std::size_t k = 0; k < c.samples; ++k) {
    ctrl.measure(plant.respond(ctrl.control()));
    const double eps = plant.last_eps();
    sum2 += eps * eps;
    worst = std::max(worst, std::abs((ctrl.last().e - clean.e[k]) + eps));
  }
  // Rounding only: the reference-induced part of e is ~1e-4 m, eps ~2.5e-8 m.
  EXPECT_LT(worst, 1e-14);
  EXPECT_NEAR(std::sqrt(sum2 / c.samples), c.noise.lambda, 0.05 * c.noise.lambda);
}

TEST(Plant, NoiseIsSeededPerTask) {
  const TaskData a = run_paper_task(NoiseModel::kInverseSensitivity, 5, 3);
  const TaskData b = run_paper_task(NoiseModel::kInverseSensitivity, 5, 3);
  const TaskData other_task = run_paper_task(NoiseModel::kInverseSensitivity, 5, 4);
  const TaskData other_seed = run_paper_task(NoiseModel::kInverseSensitivity, 6, 3);
  EXPECT_EQ(a.y, b.y);  // a task re-run alone is identical
  EXPECT_NE(a.y, other_task.y);
  EXPECT_NE(a.y, other_seed.y);
}

TEST(Plant, ColouredNoiseMustBeStable) {
  RigConfig c = paper_setup();
  c.noise.model = NoiseModel::kColoured;
  c.noise.h = TransferFunction(Polynomial({1.0}), Polynomial({1.0, -1.5}));
  EXPECT_THROW(PlantEmulator(true_plant(c), c.noise, c.feedback, 1), UnstableFilterError);
  c.noise.h = TransferFunction(Polynomial({1.0}), Polynomial({1.0, -0.5}));
  EXPECT_NO_THROW(PlantEmulator(true_plant(c), c.noise, c.feedback, 1));
}

}  // namespace
}  // namespace ffrig
