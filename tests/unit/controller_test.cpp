#include "ffrig/controller.hpp"

#include <gtest/gtest.h>

#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

TEST(Controller, OutputIsCffOfRPlusCfbOfE) {
  // Check the per-sample controller against whole-signal filtering of the recorded r and e.
  const RigConfig c = paper_setup();
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  TaskData d;
  run_task(ctrl, plant, c.theta_init, 0, 0, d);
  const auto u_ff = filter_signal(TransferFunction::fir(c.basis.feedforward(c.theta_init)), d.r);
  const auto u_fb = filter_signal(c.feedback, d.e);
  for (std::size_t k = 0; k < d.r.size(); ++k) {
    ASSERT_EQ(d.u[k], u_ff[k] + u_fb[k]) << "sample " << k;
    ASSERT_EQ(d.e[k], d.r[k] - d.y[k]) << "sample " << k;
  }
}

TEST(Controller, BeginTaskRestartsFromRestWithTheNewTheta) {
  const RigConfig c = paper_setup();
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  ctrl.begin_task(c.theta_init);
  for (int k = 0; k < 500; ++k) {
    ctrl.control();
    ctrl.measure(0.0);
  }
  ctrl.begin_task(c.theta0);
  EXPECT_EQ(ctrl.next_sample(), 0);
  EXPECT_EQ(ctrl.theta(), c.theta0);
  // r(0) = 0, rest state: u(0) = 0.
  EXPECT_EQ(ctrl.control(), 0.0);
}

TEST(Controller, RejectsFeedbackWithDirectFeedthrough) {
  const RigConfig c = paper_setup();
  const TransferFunction biproper(Polynomial({1.0, 0.5}), Polynomial({1.0, -0.5}));
  EXPECT_THROW(FeedbackFeedforwardController(biproper, c.basis, reference_signal(c)), ConfigError);
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  EXPECT_THROW(ctrl.begin_task(Eigen::Vector3d(1, 2, 3)), ConfigError);
}

}  // namespace
}  // namespace ffrig
