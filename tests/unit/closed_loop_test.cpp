// One task of the closed loop in-process (closed_loop.hpp): what a task records sample by
// sample, determinism from (task, realization) with reused buffers, the noise as the only part
// that depends on them, and the loop's linearity in theta.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

#include "ffrig/closed_loop.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

TEST(ClosedLoop, ATaskRecordsTheReferenceAndTheServoErrorOfEverySample) {
  const RigConfig c = paper_setup();
  const std::vector<double> r = reference_signal(c);
  const TaskData d = test::paper_task(c, c.theta_init, 4, 2);
  EXPECT_EQ(d.task, 4);
  EXPECT_EQ(d.theta, c.theta_init);
  ASSERT_EQ(d.r.size(), r.size());
  ASSERT_EQ(d.u.size(), r.size());
  ASSERT_EQ(d.y.size(), r.size());
  ASSERT_EQ(d.e.size(), r.size());
  EXPECT_TRUE(test::same_bits(d.r, r));
  for (std::size_t k = 0; k < r.size(); ++k) ASSERT_EQ(d.e[k], d.r[k] - d.y[k]) << "k " << k;
}

TEST(ClosedLoop, TheSameTaskAndRealizationGiveTheSameBitsInReusedBuffers) {
  const RigConfig c = paper_setup();
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  TaskData first, reused, other;
  run_task(ctrl, plant, c.theta_init, 3, 1, first);
  run_task(ctrl, plant, c.theta0, 7, 5, reused);  // the buffers hold another task now
  run_task(ctrl, plant, c.theta_init, 3, 1, reused);
  EXPECT_TRUE(test::same_bits(first.y, reused.y));
  EXPECT_TRUE(test::same_bits(first.u, reused.u));
  EXPECT_TRUE(test::same_bits(first.e, reused.e));
  // Another realization of the same task: other noise, so another output.
  run_task(ctrl, plant, c.theta_init, 3, 2, other);
  EXPECT_FALSE(test::same_bits(first.y, other.y));
}

TEST(ClosedLoop, WithoutNoiseTheTaskAndRealizationDoNotMatter) {
  RigConfig c = paper_setup();
  c.noise.model = NoiseModel::kNone;
  const TaskData a = test::paper_task(c, c.theta_init, 0, 0);
  const TaskData b = test::paper_task(c, c.theta_init, 9, 4);
  EXPECT_TRUE(test::same_bits(a.y, b.y));
  EXPECT_TRUE(test::same_bits(a.e, b.e));
}

TEST(ClosedLoop, TheNoiseFreeErrorIsAffineInTheta) {
  // u_ff = (Psi theta) r is linear in theta and the loop is linear, so without noise
  // e(theta) = e(0) + G theta: the error at the midpoint of two thetas is the mean of their
  // errors, to the rounding of the loop's sums (1e-9 of the error's scale).
  RigConfig c = paper_setup();
  c.noise.model = NoiseModel::kNone;
  const Eigen::VectorXd mid = 0.5 * (c.theta_init + c.theta0);
  const TaskData a = test::paper_task(c, c.theta_init, 0, 0);
  const TaskData b = test::paper_task(c, c.theta0, 0, 0);
  const TaskData m = test::paper_task(c, mid, 0, 0);
  const Eigen::Map<const Eigen::VectorXd> ea(a.e.data(), a.e.size()), eb(b.e.data(), b.e.size()),
      em(m.e.data(), m.e.size());
  const double scale = ea.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  EXPECT_LE((em - 0.5 * (ea + eb)).cwiseAbs().maxCoeff(), 1e-9 * scale);
  // And theta matters: theta0 is not theta_init's error.
  EXPECT_GT((ea - eb).cwiseAbs().maxCoeff(), 1e-3 * scale);
}

}  // namespace
}  // namespace ffrig
