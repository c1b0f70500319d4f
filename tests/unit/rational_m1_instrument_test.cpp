// m1's rational instrument (rational_estimator.cpp, loop_dropped_instrument): z = [psi_i r,
// -phi_k F^j r] / A^j, the noise-free regressor with the loop dropped and the task's own
// F^j = B^j / A^j kept, and Psi r for both parts where that is the better conditioned of the two
// (A^j = 1: phi_k B^j r then lies in the span of the psi_i r). Without F^j the denominator columns
// were tilted against the numerator ones by the stage's inverse, and m1's spread was ~100 times
// opt's (docs/rational.md, "m1's instrument").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "ffrig/config_file.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rational_estimator.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/theory.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

Eigen::MatrixXd m1_instrument(const RigConfig& c, const TaskData& task) {
  return rational_instrument(loop_model(c), Method::kMethod1, task, nullptr, Eigen::MatrixXd(),
                             task.theta);
}

TEST(RationalM1Instrument, KeepsTheTasksFeedforwardInTheDenominatorColumns) {
  const RigConfig c = test::two_mass_noise_free();
  const TaskData task = test::paper_task(c, c.theta0, 0, 0);  // A(theta0) != 1
  std::vector<double> fr;
  filter_signal_extended_into(c.basis.cff(task.theta), task.r, fr);
  const Eigen::MatrixXd expected = rational_columns(c.basis, task.theta, task.r, fr);
  EXPECT_EQ(m1_instrument(c, task), expected);
}

TEST(RationalM1Instrument, TakesPsiRForBothPartsWhereTheDenominatorIsOne) {
  const RigConfig c = test::two_mass_noise_free();
  const TaskData task = test::paper_task(c, c.theta_init, 0, 0);  // the rigid body: A = 1
  EXPECT_EQ(m1_instrument(c, task), rational_columns(c.basis, task.theta, task.r, task.r));
}

TEST(RationalM1Instrument, TableIStdNearOptsOnTheExample) {
  // Table I is deterministic (no sampling error). At theta0 of examples/two_mass/stage.toml m1's
  // std is 1.2-1.9 times opt's per parameter, measured; with Psi r for both parts it was 13-109
  // times (and its study spread 76-261 times opt's). The bound 3 is the measured ratio with a
  // margin, far below the old form's.
  const RigConfig c =
      load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/examples/two_mass/stage.toml");
  const RigConfig quiet = load_rig_config(
      std::string(FFRIG_SOURCE_DIR) + "/examples/two_mass/stage.toml", {"noise.lambda=0.0"});
  const LoopModel model = loop_model(c);
  const TaskData loop = test::paper_task(quiet, c.theta0, 0, 0);
  const TheoryPoint at{c.theta0, c.theta0, c.theta0, &loop};
  TheorySettings settings;
  settings.noise = c.noise.model;
  const auto m1 =
      asymptotic_covariance(Method::kMethod1, model, loop.r, c.noise.lambda, at, settings);
  const auto opt =
      asymptotic_covariance(Method::kOptimal, model, loop.r, c.noise.lambda, at, settings);
  ASSERT_TRUE(m1.has_value());
  ASSERT_TRUE(opt.has_value());
  for (Eigen::Index i = 0; i < c.theta0.size(); ++i) {
    const std::string name = c.basis[static_cast<std::size_t>(i)].name;
    const double ratio = std::sqrt((*m1)(i, i) / (*opt)(i, i));
    std::printf("theta_%s: m1 / opt Table I std %.3f\n", name.c_str(), ratio);
    EXPECT_GE(ratio, 1.0) << "opt is the minimum-variance instrument: theta_" << name;
    EXPECT_LT(ratio, 3.0) << "theta_" << name;
  }
}

}  // namespace
}  // namespace ffrig
