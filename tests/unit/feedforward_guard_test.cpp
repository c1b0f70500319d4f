// The guard on a rational Cff = B/A (feedforward_guard.hpp), against roots placed by hand: with
// the one denominator function phi = q^-1, A(theta) = 1 + theta_a q^-1 has its root at
// z = -theta_a, so |theta_a| < 1 runs and |theta_a| >= 1 (on or outside the circle) is refused.
#include "ffrig/feedforward_guard.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>

#include "ffrig/errors.hpp"
#include "ffrig/instruments.hpp"
#include "two_mass_setup.hpp"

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

// (Cfb + Cff(theta))^-1 = Dc A / (Nc A + Dc B): every rational instrument filters the task's y by
// it, so a theta where it is unstable would leave the session stuck there (the example's study:
// 241 of m1's 1000 realizations failed every update after applying one). A theta0 with its snap
// coefficient negated (a polynomial's fit of the anti-resonance) keeps A(theta) as it is, stable,
// and makes the loop filter unstable.
TEST(FeedforwardGuard, AnUnstableLoopFilterIsRefusedNamingItsPole) {
  const RigConfig c = test::two_mass_setup();
  EXPECT_EQ(refused_feedforward(c.basis, c.feedback, c.theta0), "");
  EXPECT_EQ(refused_feedforward(c.basis, c.feedback, c.theta_init), "");
  Eigen::VectorXd theta = c.theta0;
  theta[2] = -theta[2];
  ASSERT_EQ(unstable_feedforward(c.basis, theta), "");  // A(theta) is theta0's
  double pole = 0.0;
  try {
    inverse_loop_filter(LoopModel{c.feedback, c.basis, std::nullopt}, theta);
  } catch (const UnstableFilterError& e) {
    pole = e.max_pole_magnitude();
  }
  ASSERT_GE(pole, 1.0);
  const std::string why = refused_feedforward(c.basis, c.feedback, theta);
  EXPECT_NE(why.find("not applied"), std::string::npos) << why;
  EXPECT_NE(why.find(fmt::format("largest pole magnitude {:.6f}", pole)), std::string::npos) << why;
  EXPECT_NE(why.find("start nearer"), std::string::npos) << why;  // what to do
  // An unstable A(theta) keeps its own words.
  theta[4] = -theta[4];
  EXPECT_EQ(refused_feedforward(c.basis, c.feedback, theta), unstable_feedforward(c.basis, theta));
}

TEST(FeedforwardGuard, APolynomialBasisIsNeverRefusedForItsLoopFilter) {
  // Its results do not depend on the rational code: the same unstable filter runs as before.
  RigConfig c = paper_setup();
  const Eigen::Vector2d theta(22.0, -3e-3);
  ASSERT_THROW(inverse_loop_filter(LoopModel{c.feedback, c.basis, std::nullopt}, theta),
               UnstableFilterError);
  EXPECT_EQ(refused_feedforward(c.basis, c.feedback, theta), "");
}

}  // namespace
}  // namespace ffrig
