// The guard's holes from issue 12, each with hand values: -0 at a bound of 0, a step from 0,
// strict bounds, signs, and limits that could let a non-finite or out-of-bounds force through.
#include "ffrig/update_limits.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ffrig {
namespace {

const std::vector<std::string> kNames = {"a", "s"};
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

UpdateLimits paper_like() {
  UpdateLimits l;
  l.lower = Eigen::Vector2d(0.0, 0.0);
  l.upper = Eigen::Vector2d(1000.0, 1e-2);
  l.max_relative_step = 10.0;
  l.min_step = Eigen::Vector2d(1.0, 1e-6);
  return l;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(UpdateLimits, NegativeZeroIsNotInsideABoundOfZero) {
  const UpdateLimits l = paper_like();
  const UpdateDecision d =
      check_update(l, Eigen::Vector2d(16, 1e-5), Eigen::Vector2d(-0.0, 0.0), kNames);
  EXPECT_FALSE(d.accepted);
  EXPECT_TRUE(has(d.reason, "theta_a = -0 is not above its lower bound 0")) << d.reason;
  // +0 is refused alike: the bounds are exclusive.
  EXPECT_FALSE(
      check_update(l, Eigen::Vector2d(16, 1e-5), Eigen::Vector2d(0.0, 1e-5), kNames).accepted);
}

TEST(UpdateLimits, BoundsAreExclusive) {
  const UpdateLimits l = paper_like();
  const Eigen::Vector2d cur(500, 5e-3);
  EXPECT_FALSE(check_update(l, cur, Eigen::Vector2d(1000.0, 5e-3), kNames).accepted);
  EXPECT_TRUE(check_update(l, cur, Eigen::Vector2d(999.0, 5e-3), kNames).accepted);
  EXPECT_TRUE(has(check_update(l, cur, Eigen::Vector2d(500, 1e-2), kNames).reason,
                  "theta_s = 0.01 is not below its upper bound 0.01"));
}

TEST(UpdateLimits, SignConstraintRefusesZeroOfEitherSign) {
  UpdateLimits l;  // no bounds: only the signs
  l.sign = {SignConstraint::kPositive, SignConstraint::kNegative};
  l.min_step = Eigen::Vector2d(10.0, 10.0);
  const Eigen::Vector2d cur(1.0, -1.0);
  EXPECT_TRUE(check_update(l, cur, Eigen::Vector2d(2.0, -2.0), kNames).accepted);
  EXPECT_TRUE(has(check_update(l, cur, Eigen::Vector2d(-0.0, -1.0), kNames).reason,
                  "theta_a = -0 is not positive"));
  EXPECT_TRUE(has(check_update(l, cur, Eigen::Vector2d(1.0, -0.0), kNames).reason,
                  "theta_s = -0 is not negative"));
  EXPECT_TRUE(has(check_update(l, cur, Eigen::Vector2d(1.0, 0.5), kNames).reason,
                  "theta_s = 0.5 is not negative"));
}

TEST(UpdateLimits, StepFromZeroIsLimitedByTheFloor) {
  UpdateLimits l;
  l.max_relative_step = 10.0;
  l.min_step = Eigen::Vector2d(1.0, 1e-6);
  // The case: at theta = 0 the relative limit is 0 * 10 = 0; [30, 4e-5] was applied.
  const Eigen::Vector2d zero(0.0, 0.0);
  const UpdateDecision d = check_update(l, zero, Eigen::Vector2d(30, 4e-5), kNames);
  EXPECT_FALSE(d.accepted);
  EXPECT_TRUE(has(d.reason, "theta_a would move by 30 from 0 (limit 1")) << d.reason;
  EXPECT_TRUE(check_update(l, zero, Eigen::Vector2d(1.0, 1e-6), kNames).accepted);
  EXPECT_FALSE(check_update(l, zero, Eigen::Vector2d(1.0, 1.1e-6), kNames).accepted);
  // Near zero the floor still rules: 10 x 0.01 = 0.1 < 1.
  EXPECT_TRUE(check_update(l, Eigen::Vector2d(0.01, 0), Eigen::Vector2d(1.01, 0), kNames).accepted);
  EXPECT_FALSE(
      check_update(l, Eigen::Vector2d(0.01, 0), Eigen::Vector2d(1.02, 0), kNames).accepted);
  // Far from zero the relative limit rules: 10 x 16 = 160.
  EXPECT_TRUE(
      check_update(l, Eigen::Vector2d(16, 1e-5), Eigen::Vector2d(176, 1e-5), kNames).accepted);
  EXPECT_FALSE(
      check_update(l, Eigen::Vector2d(16, 1e-5), Eigen::Vector2d(176.5, 1e-5), kNames).accepted);
}

TEST(UpdateLimits, NoFloorMeansNoMoveFromZero) {
  UpdateLimits l;  // min_step empty: 0
  EXPECT_FALSE(check_update(l, Eigen::Vector2d(0, 1), Eigen::Vector2d(1e-300, 1), kNames).accepted);
  EXPECT_TRUE(check_update(l, Eigen::Vector2d(0, 1), Eigen::Vector2d(0, 2), kNames).accepted);
}

TEST(UpdateLimits, AParameterAtZeroMovesWithinItsIntervalWithoutMinStep) {
  UpdateLimits l;  // an own basis: no min_step; interval_steps 4 by default
  const Eigen::Vector2d cur(10.0, 0.0);
  // The case: theta_j = 0 and a step of 9.5e-8 with a std of 5e-8 (half-width 9.8e-8).
  const Eigen::Vector2d std(0.01, 5e-8);
  EXPECT_TRUE(check_update(l, cur, Eigen::Vector2d(10.5, 9.5e-8), kNames, std).accepted);
  // Up to 4 half-widths (4 x 1.96 x 5e-8 = 3.92e-7), and not beyond.
  EXPECT_TRUE(check_update(l, cur, Eigen::Vector2d(10.5, -3.9e-7), kNames, std).accepted);
  const UpdateDecision d = check_update(l, cur, Eigen::Vector2d(10.5, 4e-7), kNames, std);
  EXPECT_FALSE(d.accepted);
  EXPECT_TRUE(has(d.reason, "theta_s would move by 4e-07 from 0 (limit 3.91992797e-07"))
      << d.reason;
  EXPECT_TRUE(has(d.reason, "interval_steps 4 x the update's 95% half-width 9.79981992e-08"))
      << d.reason;
  // Without the update's std (or with interval_steps 0) a parameter at 0 does not move.
  EXPECT_FALSE(check_update(l, cur, Eigen::Vector2d(10.5, 9.5e-8), kNames).accepted);
  l.interval_steps = 0.0;
  EXPECT_FALSE(check_update(l, cur, Eigen::Vector2d(10.5, 9.5e-8), kNames, std).accepted);
}

TEST(UpdateLimits, AWildStepFromZeroIsStillRefused) {
  UpdateLimits l;
  const Eigen::Vector2d cur(10.0, 0.0);
  // A step of 1 from 0 that the update itself is sure of to 1e-6: not what its data allow.
  const UpdateDecision d =
      check_update(l, cur, Eigen::Vector2d(10.0, 1.0), kNames, Eigen::Vector2d(0.01, 1e-6));
  EXPECT_FALSE(d.accepted);
  EXPECT_TRUE(has(d.reason, "theta_s would move by 1 from 0")) << d.reason;
  // At 0 the refusal names the key that lets the parameter move; away from 0 it does not.
  EXPECT_TRUE(has(d.reason, "to let it leave 0 by more on one update, raise [limits] min_step[1]"))
      << d.reason;
  const UpdateDecision away =
      check_update(l, Eigen::Vector2d(10.0, 1e-3), Eigen::Vector2d(10.0, 1.0), kNames,
                   Eigen::Vector2d(0.01, 1e-6));
  EXPECT_FALSE(away.accepted);
  EXPECT_FALSE(has(away.reason, "leave 0")) << away.reason;
  // A std that says nothing (NaN, negative, infinite) floors nothing.
  for (double bad : {kNaN, -1.0, kInf})
    EXPECT_FALSE(
        check_update(l, cur, Eigen::Vector2d(10.0, 1e-9), kNames, Eigen::Vector2d(0.01, bad))
            .accepted)
        << bad;
  // The relative limit still rules a large theta: 10 x 10 = 100, whatever the interval.
  EXPECT_FALSE(check_update(l, cur, Eigen::Vector2d(111.0, 0.0), kNames, Eigen::Vector2d(1.0, 0.0))
                   .accepted);
}

TEST(UpdateLimits, IntervalStepsMustBeFiniteAndNonNegative) {
  UpdateLimits l;
  EXPECT_EQ(limits_problem(l, 2), "");
  l.interval_steps = -1.0;
  EXPECT_TRUE(has(limits_problem(l, 2), "[limits] interval_steps = -1 must be finite and >= 0"));
  l.interval_steps = kInf;
  EXPECT_FALSE(limits_problem(l, 2).empty());
}

TEST(UpdateLimits, NonFiniteProposalsAreRefused) {
  const UpdateLimits l = paper_like();
  const Eigen::Vector2d cur(16, 1e-5);
  EXPECT_TRUE(has(check_update(l, cur, Eigen::Vector2d(kNaN, 1e-5), kNames).reason,
                  "theta_a = nan is not finite"));
  EXPECT_TRUE(has(check_update(l, cur, Eigen::Vector2d(16, -kInf), kNames).reason,
                  "theta_s = -inf is not finite"));
}

TEST(UpdateLimits, CanonicalZeroHasThePositiveBitPattern) {
  Eigen::VectorXd t = Eigen::Vector3d(-0.0, 0.0, -2.5);
  canonicalize_zeros(t);
  EXPECT_FALSE(std::signbit(t[0]));
  EXPECT_FALSE(std::signbit(t[1]));
  EXPECT_EQ(t[2], -2.5);
}

TEST(UpdateLimits, UnsoundLimitsAreNamed) {
  UpdateLimits l = paper_like();
  EXPECT_EQ(limits_problem(l, 2), "");
  l.lower = Eigen::Vector2d(10.0, 0.0);
  l.upper = Eigen::Vector2d(1.0, 1.0);
  EXPECT_TRUE(has(limits_problem(l, 2), "[limits] lower[0] = 10 is not below upper[0] = 1"));
  l = paper_like();
  l.upper[1] = 0.0;  // empty interval
  EXPECT_TRUE(has(limits_problem(l, 2), "lower[1] = 0 is not below upper[1] = 0"));
  l = paper_like();
  l.max_relative_step = kInf;
  EXPECT_TRUE(has(limits_problem(l, 2), "max_relative_step = inf must be finite"));
  l.max_relative_step = kNaN;
  EXPECT_TRUE(has(limits_problem(l, 2), "max_relative_step = nan must be finite"));
  l = paper_like();
  l.min_step[1] = kInf;
  EXPECT_TRUE(has(limits_problem(l, 2), "[limits] min_step[1] = inf"));
  l.min_step[1] = -1.0;
  EXPECT_TRUE(has(limits_problem(l, 2), "[limits] min_step[1] = -1"));
  l = paper_like();
  l.lower[0] = kNaN;
  EXPECT_TRUE(has(limits_problem(l, 2), "[limits] lower[0] is NaN"));
  l = paper_like();
  EXPECT_TRUE(has(limits_problem(l, 3), "[limits] lower has 2 entries, the basis 3"));
}

TEST(UpdateLimits, OutsideLimitsNamesTheFirstBadEntry) {
  const UpdateLimits l = paper_like();
  EXPECT_EQ(outside_limits(l, Eigen::Vector2d(16, 1e-5), kNames), "");
  EXPECT_EQ(outside_limits(l, Eigen::Vector2d(16, 2e-2), kNames),
            "theta_s = 0.02 is not below its upper bound 0.01");
}

}  // namespace
}  // namespace ffrig
