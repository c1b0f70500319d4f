// The comparison of two instruments' intervals (residual_diagnostics.hpp, instruments_disagree):
// the normalised difference and its Bonferroni bound by hand. (The model-set alarm on plants in
// and outside the model set: model_set_test.cpp, ModelSetDiagnostics.*.)
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "ffrig/residual_diagnostics.hpp"

namespace ffrig {
namespace {

TEST(InstrumentsDisagree, TheLargestNormalisedDifferenceByHand) {
  // Parameter 0: |1 - 4| / sqrt(3^2 + 4^2) = 3 / 5; parameter 1: |2 - 0.5| / sqrt(0.3^2 + 0.4^2)
  // = 1.5 / 0.5 = 3, the largest. Bound at alpha = 0.01 over 2 parameters: z_{1 - 0.0025}.
  const Disagreement d =
      instruments_disagree(Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(3.0, 0.3),
                           Eigen::Vector2d(4.0, 0.5), Eigen::Vector2d(4.0, 0.4), 0.01);
  EXPECT_NEAR(d.statistic, 3.0, 1e-12);
  EXPECT_EQ(d.parameter, 1);
  EXPECT_NEAR(d.bound, 2.807033768343811, 1e-9);
  EXPECT_TRUE(d.disagree);  // 3 > 2.807
}

TEST(InstrumentsDisagree, WithinTheBoundTheyAgree) {
  // One parameter at alpha = 0.05: the bound is z_{0.975} = 1.959964; 1.9 stds apart agree.
  const Eigen::VectorXd a = Eigen::VectorXd::Constant(1, 10.0), b = a.array() + 1.9;
  const Eigen::VectorXd s = Eigen::VectorXd::Constant(1, 1.0 / std::sqrt(2.0));
  const Disagreement d = instruments_disagree(a, s, b, s, 0.05);
  EXPECT_NEAR(d.statistic, 1.9, 1e-12);
  EXPECT_NEAR(d.bound, 1.959963984540054, 1e-9);
  EXPECT_FALSE(d.disagree);
  // The comparison is symmetric in the two instruments.
  EXPECT_EQ(instruments_disagree(b, s, a, s, 0.05).statistic, d.statistic);
}

TEST(InstrumentsDisagree, MismatchedOrExactEstimatesRaiseNothing) {
  const Eigen::Vector2d theta(1.0, 2.0), zero = Eigen::Vector2d::Zero();
  // Sizes that do not match: nothing compared, nothing flagged.
  const Disagreement m = instruments_disagree(theta, theta, Eigen::Vector3d::Ones(), theta);
  EXPECT_FALSE(m.disagree);
  EXPECT_EQ(m.statistic, 0.0);
  // Both stds zero (exact estimates, e.g. theta_init): no normalised difference, not infinity.
  const Disagreement e = instruments_disagree(theta, zero, theta + Eigen::Vector2d(1, 1), zero);
  EXPECT_EQ(e.statistic, 0.0);
  EXPECT_FALSE(e.disagree);
}

}  // namespace
}  // namespace ffrig
