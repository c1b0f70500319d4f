// The study's statistics (statistics.hpp): the worst-case distance by hand, a parameter whose
// true value is 0 measured against its spread, and the 95 % quantile the intervals use.
#include "ffrig/study/statistics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <boost/math/distributions/normal.hpp>
#include <cmath>

namespace ffrig::study {
namespace {

TEST(RelativeDistance, TheLargestRelativeDeviationByHand) {
  // |11 - 10| / 10 = 0.1 and |-1.5 - (-2)| / 2 = 0.25: the second is the distance.
  const Eigen::Vector2d theta0(10.0, -2.0), theta(11.0, -1.5);
  EXPECT_DOUBLE_EQ(relative_distance(theta, theta0, Eigen::Vector2d(1.0, 1.0)), 0.25);
  // At theta0 itself: 0, whatever the scales.
  EXPECT_EQ(relative_distance(theta0, theta0, Eigen::Vector2d(0.0, NAN)), 0.0);
}

TEST(RelativeDistance, AZeroParameterIsMeasuredAgainstItsSpread) {
  // theta0_1 = 0: |0.3| / 0.1 = 3 (its Monte Carlo std), not |0.3| / 0 = inf.
  const Eigen::Vector2d theta0(10.0, 0.0), theta(10.5, 0.3);
  EXPECT_DOUBLE_EQ(relative_distance(theta, theta0, Eigen::Vector2d(NAN, 0.1)), 3.0);
  // A scale of 0 or NaN there leaves the parameter out: only 0.5 / 10 counts.
  EXPECT_DOUBLE_EQ(relative_distance(theta, theta0, Eigen::Vector2d(NAN, 0.0)), 0.05);
  EXPECT_DOUBLE_EQ(relative_distance(theta, theta0, Eigen::Vector2d(1.0, NAN)), 0.05);
}

TEST(RelativeDistance, TheSignOfTheDeviationDoesNotMatter) {
  const Eigen::Vector3d theta0(4.0, 8.0, 16.0);
  const Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  const Eigen::Vector3d above = theta0 + Eigen::Vector3d(1.0, 1.0, 1.0);
  const Eigen::Vector3d below = theta0 - Eigen::Vector3d(1.0, 1.0, 1.0);
  EXPECT_EQ(relative_distance(above, theta0, scale), relative_distance(below, theta0, scale));
  EXPECT_DOUBLE_EQ(relative_distance(above, theta0, scale), 0.25);  // 1 / 4, the smallest theta0
}

TEST(Statistics, Z95IsTheTwoSidedNormalQuantile) {
  EXPECT_NEAR(kZ95, boost::math::quantile(boost::math::normal(), 0.975), 1e-15);
}

}  // namespace
}  // namespace ffrig::study
