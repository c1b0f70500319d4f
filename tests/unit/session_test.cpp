#include "ffrig/session.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "ffrig/errors.hpp"

namespace ffrig {
namespace {

std::vector<Eigen::VectorXd> thetas(const RigConfig& c, int tasks, std::uint64_t realization = 0) {
  InProcessSession s(c, realization);
  std::vector<Eigen::VectorXd> out;
  for (int j = 0; j < tasks; ++j) out.push_back(s.run_next_task().theta_after);
  return out;
}

TEST(Session, ConfigAndSeedFixTheRun) {
  const RigConfig c = paper_setup();
  EXPECT_EQ(thetas(c, 3), thetas(c, 3));  // bit for bit
  RigConfig other = c;
  other.seed = 2;
  EXPECT_NE(thetas(c, 3), thetas(other, 3));
  EXPECT_NE(thetas(c, 3, 0), thetas(c, 3, 1));  // realizations differ
}

TEST(Session, InterleavedTasksEqualOneByOne) {
  // run_next_tasks interleaves the closed loops of several sessions; each must get exactly the
  // theta sequence and servo data it gets alone.
  std::vector<std::unique_ptr<InProcessSession>> alone, together;
  std::vector<InProcessSession*> ptrs;
  for (Method m : {Method::kMethod1, Method::kMethod2, Method::kProposed}) {
    RigConfig c = paper_setup();
    c.estimator.method = m;
    alone.push_back(std::make_unique<InProcessSession>(c, 3));
    together.push_back(std::make_unique<InProcessSession>(c, 3));
    ptrs.push_back(together.back().get());
  }
  TaskOutcome out[3];
  for (int t = 0; t < 4; ++t) {
    InProcessSession::run_next_tasks(ptrs.data(), ptrs.size(), out);
    for (std::size_t i = 0; i < alone.size(); ++i) {
      const TaskOutcome a = alone[i]->run_next_task();
      EXPECT_EQ(a.theta_after, out[i].theta_after);
      EXPECT_EQ(a.update_due, out[i].update_due);
      EXPECT_EQ(alone[i]->last_task().y, together[i]->last_task().y);
      EXPECT_EQ(alone[i]->last_task().u, together[i]->last_task().u);
    }
  }
}

TEST(Session, ProposedConvergesToTheta0) {
  const RigConfig c = paper_setup();
  InProcessSession s(c);
  TaskOutcome t;
  for (int j = 0; j < 4; ++j) t = s.run_next_task();
  ASSERT_TRUE(t.update);
  for (Eigen::Index i = 0; i < 2; ++i)
    EXPECT_LT(std::abs(t.theta_after[i] - c.theta0[i]), 5.0 * t.update->std[i]) << i;
  // The servo error is down to the noise once theta is tuned (lambda = 2.5e-8 m).
  EXPECT_LT(t.error.rms, 1.2 * c.noise.lambda);
}

TEST(Session, Method2UsesTaskPairsWithTheSameTheta) {
  RigConfig c = paper_setup();
  c.estimator.method = Method::kMethod2;
  InProcessSession s(c);
  const TaskOutcome t0 = s.run_next_task(), t1 = s.run_next_task(), t2 = s.run_next_task();
  EXPECT_FALSE(t0.update_due);
  EXPECT_EQ(t0.theta_after, c.theta_init);
  ASSERT_TRUE(t1.update);
  EXPECT_EQ(t1.update->task, 0);
  EXPECT_EQ(t1.update->second_task, 1);
  EXPECT_EQ(t1.theta, c.theta_init);
  EXPECT_EQ(t2.theta, t1.update->theta_next);
  EXPECT_FALSE(t2.update_due);
}

TEST(Session, RejectedUpdateKeepsTheta) {
  RigConfig c = paper_setup();
  c.limits.upper[0] = 20.0;  // theta_a would go to 22
  InProcessSession s(c);
  const TaskOutcome t = s.run_next_task();
  ASSERT_TRUE(t.update);
  EXPECT_FALSE(t.decision.accepted);
  EXPECT_NE(t.decision.reason.find("theta_a"), std::string::npos) << t.decision.reason;
  EXPECT_EQ(t.theta_after, c.theta_init);
  EXPECT_EQ(s.theta(), c.theta_init);
}

TEST(Session, EstimatorErrorKeepsThetaAndSaysWhy) {
  RigConfig c = paper_setup();
  c.reference.moves = {};  // r = 0: nothing to learn from
  InProcessSession s(c);
  const TaskOutcome t = s.run_next_task();
  EXPECT_TRUE(t.update_due);
  EXPECT_FALSE(t.update);
  EXPECT_NE(t.estimator_error.find("does not excite"), std::string::npos);
  EXPECT_EQ(s.theta(), c.theta_init);
}

TEST(Session, InvalidConfigIsRefusedAtStart) {
  RigConfig c = paper_setup();
  c.theta_init = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(InProcessSession{c}, ConfigError);
}

TEST(UpdateLimits, NamesWhatIsWrong) {
  UpdateLimits l;
  l.lower = Eigen::Vector2d(0, 0);
  l.upper = Eigen::Vector2d(100, 1);
  l.max_relative_step = 0.5;
  const Eigen::Vector2d cur(10, 0.1);
  EXPECT_TRUE(check_update(l, cur, Eigen::Vector2d(12, 0.12), {"a", "s"}).accepted);
  EXPECT_NE(check_update(l, cur, Eigen::Vector2d(NAN, 0.1), {"a", "s"}).reason.find("theta_a"),
            std::string::npos);
  EXPECT_NE(check_update(l, cur, Eigen::Vector2d(10, -0.1), {"a", "s"}).reason.find("lower bound"),
            std::string::npos);
  EXPECT_NE(check_update(l, cur, Eigen::Vector2d(10, 0.2), {"a", "s"}).reason.find("theta_s"),
            std::string::npos);
  EXPECT_FALSE(check_update(l, cur, Eigen::Vector3d(10, 0.1, 1), {"a", "s"}).accepted);
}

}  // namespace
}  // namespace ffrig
