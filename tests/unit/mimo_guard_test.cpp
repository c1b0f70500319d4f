// The per-axis guard (mimo_guard.hpp) on the H-drive's structure: each axis decides on the
// entries that feed its drive, and only the accepted axes' parameters move.
#include "ffrig/mimo_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mimo_setup.hpp"

namespace ffrig {
namespace {

TEST(MimoGuard, EachAxisOwnsTheEntriesThatFeedItsDrive) {
  const test::HDrive h = test::hdrive();  // [v_xx, a_xx, a_xy, a_yx, v_yy, a_yy]
  EXPECT_EQ(axis_parameters(h.model.cff, 0), (std::vector<Eigen::Index>{0, 1, 2}));
  EXPECT_EQ(axis_parameters(h.model.cff, 1), (std::vector<Eigen::Index>{3, 4, 5}));
  Eigen::VectorXd v(6);
  v << 0, 1, 2, 3, 4, 5;
  EXPECT_EQ(select(v, {2, 5}), Eigen::Vector2d(2, 5));
  UpdateLimits l;
  l.lower = -v;
  l.sign.assign(6, SignConstraint::kAny);
  l.sign[5] = SignConstraint::kPositive;
  const UpdateLimits s = select_limits(l, {1, 5});
  EXPECT_EQ(s.lower, Eigen::Vector2d(-1, -5));
  EXPECT_EQ(s.sign, (std::vector<SignConstraint>{SignConstraint::kAny, SignConstraint::kPositive}));
  EXPECT_EQ(s.upper.size(), 0);
}

TEST(MimoGuard, ARefusedAxisKeepsItsThetaAndTheOtherMoves) {
  const test::HDrive h = test::hdrive();
  const std::vector<std::string> names = h.model.cff.names(h.model.axis_names);
  UpdateLimits limits;
  limits.min_step = Eigen::VectorXd::Constant(6, 50.0);
  limits.min_step[3] = 0.1;  // a[y,x] may leave 0 by 0.1 only
  const std::vector<UpdateDecision> d =
      check_mimo_update(h.model.cff, limits, h.theta_init, h.theta0, names);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_TRUE(d[0].accepted) << d[0].reason;
  EXPECT_FALSE(d[1].accepted);
  EXPECT_NE(d[1].reason.find("theta_a[y,x] would move by 1.2 from 0"), std::string::npos)
      << d[1].reason;
  // The floor's key is the entry's own: y <- x's min_step[0], not [limits] min_step[0].
  EXPECT_NE(d[1].reason.find("raise min_step[0] of its [[feedforward]] entry"), std::string::npos)
      << d[1].reason;
  // The rig's controller of axis y decides on its row alone (its one-axis view's limits): the
  // same function, the same words.
  const std::vector<Eigen::Index> y = axis_parameters(h.model.cff, 1);
  std::vector<std::string> row_names;
  for (Eigen::Index i : y) row_names.push_back(names[static_cast<std::size_t>(i)]);
  const UpdateDecision row =
      check_axis_update(h.model.cff, 1, select_limits(limits, y), select(h.theta_init, y),
                        select(h.theta0, y), row_names);
  EXPECT_FALSE(row.accepted);
  EXPECT_EQ(row.reason, d[1].reason);
  EXPECT_EQ(row.reason.find("[limits] min_step"), std::string::npos) << row.reason;
  Eigen::VectorXd current = h.theta_init;
  current[4] = -0.0;
  const Eigen::VectorXd next = apply_axis_decisions(h.model.cff, current, h.theta0, d);
  for (Eigen::Index i = 0; i < 3; ++i) EXPECT_EQ(next[i], h.theta0[i]);
  for (Eigen::Index i = 3; i < 6; ++i) EXPECT_EQ(next[i], current[i]);
  EXPECT_FALSE(std::signbit(next[4]));  // -0 made +0
}

}  // namespace
}  // namespace ffrig
