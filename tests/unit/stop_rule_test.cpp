// The stop rule (stop_rule.hpp): the Wald statistic, its chi^2 quantiles and p-value by hand,
// the covariance of the difference of two updates, and the in-process session's keep / end
// policies once an update is insignificant.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdint>

#include "ffrig/errors.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/session.hpp"
#include "ffrig/stop_rule.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

TEST(StopRule, WaldStatisticAndQuantilesByHand) {
  // chi^2 with 2 dof: P(T > t) = exp(-t / 2), so the 0.05 quantile is -2 ln 0.05.
  const WaldTest t = wald_test(Eigen::Vector2d(1.0, 0.0), Eigen::Matrix2d::Identity(), 0.05);
  EXPECT_NEAR(t.critical, -2.0 * std::log(0.05), 1e-9);
  EXPECT_NEAR(t.statistic, 1.0, 1e-15);
  EXPECT_NEAR(t.p_value, std::exp(-0.5), 1e-12);
  EXPECT_FALSE(t.significant);
  // Correlated, badly scaled: T = d^T C^-1 d whatever the units.
  Eigen::Matrix2d cov;
  cov << 4e-12, 1e-18, 1e-18, 1e-24;
  const Eigen::Vector2d d(6e-6, -3e-12);
  const double want = d.dot(cov.inverse() * d);
  const WaldTest u = wald_test(d, cov, 0.05);
  EXPECT_NEAR(u.statistic, want, 1e-9 * want);
  EXPECT_EQ(u.significant, want > u.critical);
  // 1 dof at 0.05: 1.959964^2.
  EXPECT_NEAR(wald_test(Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Identity(1, 1), 0.05).critical,
              1.959963984540054 * 1.959963984540054, 1e-9);
  // No usable covariance: no evidence of convergence.
  EXPECT_TRUE(wald_test(d, Eigen::Matrix2d::Zero(), 0.05).significant);
  EXPECT_THROW(wald_test(d, cov, 1.5), ConfigError);
  EXPECT_EQ(parse_stop_policy("keep"), StopPolicy::kKeep);
  EXPECT_THROW(parse_stop_policy("sometimes"), ConfigError);
}

TEST(StopRule, TheDifferenceIsTestedAgainstBothCovariances) {
  // theta^Delta = eta_{j+1} - eta_j: cov = P_j + P_{j-1} (stop_rule.hpp); none for theta_init.
  Eigen::Matrix2d p, q;
  p << 4.0, 1.0, 1.0, 2.0;
  q << 1.0, 0.0, 0.0, 3.0;
  EXPECT_EQ(update_difference_covariance(p, Eigen::MatrixXd()), Eigen::MatrixXd(p));
  EXPECT_EQ(update_difference_covariance(p, q), Eigen::MatrixXd(p + q));
  EXPECT_THROW(update_difference_covariance(p, Eigen::Matrix3d::Identity()), ConfigError);
  // By hand: with P_{j-1} = P_j the old test (P_j alone) sees T = 2 chi^2_2, and calls a
  // converged update insignificant with P(chi^2_2 <= q_0.95 / 2) = 1 - exp(-q_0.95 / 4) = 0.776,
  // not 0.95: the statistic halves with the summed covariance.
  const Eigen::Vector2d d(1.0, -2.0);
  EXPECT_NEAR(wald_test(d, update_difference_covariance(p, p), 0.05).statistic,
              0.5 * wald_test(d, p, 0.05).statistic, 1e-12);
  std::int64_t converged = -1;
  const StopVerdict v = apply_stop_rule(StopRule{}, d, p, q, 3, converged);
  EXPECT_NEAR(v.wald.statistic, d.dot((p + q).inverse() * d), 1e-12);
}

TEST(StopRule, TheSessionCarriesTheCovarianceOfTheThetaItApplied) {
  const RigConfig c = paper_setup();
  InProcessSession session(c);
  Eigen::MatrixXd previous;  // theta_init: exact
  for (int j = 0; j < 3; ++j) {
    const TaskOutcome t = session.run_next_task();
    ASSERT_TRUE(t.update.has_value() && t.wald.has_value());
    const WaldTest want = wald_test(
        t.update->delta, update_difference_covariance(t.update->covariance, previous), 0.05);
    EXPECT_EQ(t.wald->statistic, want.statistic) << "task " << j;
    previous = t.update->covariance;
  }
}

TEST(StopRule, SessionKeepsThetaOnceConvergedOrEnds) {
  // prop from the paper's theta_init: the first update is hugely significant, a later one is
  // not (seed 1, realization 0; a run of 8 tasks always gets there in the study's statistics).
  for (StopPolicy policy : {StopPolicy::kNever, StopPolicy::kKeep, StopPolicy::kEnd}) {
    RigConfig c = paper_setup();
    c.stop.policy = policy;
    InProcessSession session(c);
    std::int64_t converged = -1;
    Eigen::VectorXd theta_at_stop;
    for (int j = 0; j < 8; ++j) {
      const TaskOutcome t = session.run_next_task();
      ASSERT_TRUE(t.wald.has_value());
      EXPECT_EQ(t.converged, !t.wald->significant && converged < 0);
      if (t.task == 0) {
        EXPECT_TRUE(t.wald->significant);
      }
      if (converged >= 0 && policy != StopPolicy::kNever) {
        EXPECT_TRUE(t.theta_kept);
        EXPECT_EQ(t.theta_after, theta_at_stop) << "task " << t.task;
      }
      if (t.converged) {
        converged = t.task;
        theta_at_stop = t.theta;
        EXPECT_EQ(t.session_ends, policy == StopPolicy::kEnd);
        EXPECT_EQ(t.theta_kept, policy != StopPolicy::kNever);
        if (policy != StopPolicy::kNever) {
          EXPECT_EQ(t.theta_after, t.theta);
        }
      }
    }
    ASSERT_GE(converged, 1) << stop_policy_name(policy);
    EXPECT_EQ(session.converged_after(), converged);
    EXPECT_EQ(session.finished(), policy == StopPolicy::kEnd);
  }
}

}  // namespace
}  // namespace ffrig
