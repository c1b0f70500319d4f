// The guard on a rational Cff = B/A (feedforward_guard.hpp), against roots placed by hand: with
// the one denominator function phi = q^-1, A(theta) = 1 + theta_a q^-1 has its root at
// z = -theta_a, so |theta_a| < 1 runs and |theta_a| >= 1 (on or outside the circle) is refused.
#include "ffrig/feedforward_guard.hpp"

#include <gtest/gtest.h>

#include <string>

namespace ffrig {
namespace {

Basis one_pole_basis() {
  return Basis({difference_basis("a", 2, 1e-3)}, {BasisFunction{"d", Polynomial({0.0, 1.0}), ""}});
}

TEST(FeedforwardGuard, APolynomialBasisAlwaysRuns) {
  EXPECT_EQ(unstable_feedforward(Basis({difference_basis("a", 2, 1e-3)}), Eigen::VectorXd::Ones(1)),
            "");
}

TEST(FeedforwardGuard, ARootInsideTheUnitCircleRuns) {
  EXPECT_EQ(unstable_feedforward(one_pole_basis(), Eigen::Vector2d(20.0, 0.5)), "");
  EXPECT_EQ(unstable_feedforward(one_pole_basis(), Eigen::Vector2d(20.0, -0.999)), "");
}

TEST(FeedforwardGuard, ARootOnOrOutsideTheCircleIsRefusedNamingItsMagnitude) {
  const std::string outside = unstable_feedforward(one_pole_basis(), Eigen::Vector2d(20.0, -1.25));
  EXPECT_NE(outside.find("1.25"), std::string::npos) << outside;
  EXPECT_NE(unstable_feedforward(one_pole_basis(), Eigen::Vector2d(20.0, 1.0)), "");
}

}  // namespace
}  // namespace ffrig
