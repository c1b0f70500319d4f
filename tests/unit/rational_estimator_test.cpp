// The rational estimator (rational_estimator.hpp): its relation against the simulated loop and a
// numerical derivative of the rational error, and noise-free recovery of theta0 by every
// instrument.
#include "ffrig/rational_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ffrig/batched_estimator.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

const std::vector<Method>& kPaperMethods = test::paper_methods();

RigConfig noise_free() { return test::two_mass_noise_free(); }

// max_k |a_k - b_k| / max_k |b_k| of two columns.
double column_error(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff();
}

Eigen::VectorXd as_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

TEST(RationalEstimator, RelationIsExactAwayFromTheta0) {
  // e = phi (theta0 - theta^j) without noise, for a theta^j far from theta0: nothing is dropped.
  const RigConfig c = noise_free();
  const TaskData d = test::paper_task(c, c.theta_init, 0, 0);
  const Eigen::MatrixXd phi = rational_regressor(loop_model(c), d);
  // What is left is the loop's long double rounding at this theta^j: 4.2e-11 of max |e| measured
  // (2e-9 when the plant ran from double coefficients, the controller B/A and the regressor's
  // filters in double).
  const double residual = column_error(phi * (c.theta0 - c.theta_init), as_vector(d.e));
  std::printf("relation's residual: %.2e of max |e|\n", residual);
  EXPECT_LT(residual, 2e-10);
}

TEST(RationalEstimator, RegressorIsMinusTheDerivativeOfTheRationalErrorAtTheta0) {
  // Gauss-Newton's linearisation: at theta0, phi_i = -de/dtheta_i, by central differences of the
  // servo error (e of the real loop, test::paper_task), d_h = (e(+h) - e(-h)) / 2h.
  // Step and tolerance. The error of d_h relative to max|phi_i| has two parts: truncation
  // (h^2/6) e''' and rounding eps_e / (2h) with eps_e ~ 1e-12 m the loop's rounding of e
  // (AnUpdateFromTheta0MovesOnlyByTheLoopsRounding: 7e-13 at theta0).
  // - theta_b: e = S (1 - P B/A) r is affine in B, so truncation is 0 and h is taken large,
  //   h = 0.1 |theta_i|: rounding eps_e / (0.2 max|phi_i theta_i|) <= 1e-12 / (0.2 * 1e-5) = 5e-7
  //   for the weakest column (theta_j: max|phi_j theta_j| ~ 1e-5 m); tolerance 1e-6.
  // - theta_a: 1/A is lightly damped, each derivative grows by ~1/zeta = 50 per order, so the
  //   O(h^2) term of one step is ~(50 h/theta)^2 / 6: Richardson's (4 d_h - d_2h) / 3 cancels
  //   it, leaving (50 h/theta)^4 ~ 6e-6 at h = 1e-3 |theta_i|, and rounding
  //   (5/3) eps_e / (2e-3 max|phi_i theta_i|) ~ 2e-6 (theta_d1: max ~ 6e-4 m); tolerance 1e-4,
  //   a margin for the 1/zeta estimate.
  const RigConfig c = noise_free();
  const Eigen::MatrixXd phi =
      rational_regressor(loop_model(c), test::paper_task(c, c.theta0, 0, 0));
  const auto central = [&](Eigen::Index i, double h) {
    Eigen::VectorXd up = c.theta0, down = c.theta0;
    up[i] += h;
    down[i] -= h;
    return Eigen::VectorXd((as_vector(test::paper_task(c, up, 0, 0).e) -
                            as_vector(test::paper_task(c, down, 0, 0).e)) /
                           (2.0 * h));
  };
  for (Eigen::Index i = 0; i < c.theta0.size(); ++i) {
    const bool numerator = static_cast<std::size_t>(i) < c.basis.numerator_size();
    const double h = (numerator ? 1e-1 : 1e-3) * std::abs(c.theta0[i]);
    const Eigen::VectorXd derivative =
        numerator ? central(i, h)
                  : Eigen::VectorXd((4.0 * central(i, h) - central(i, 2 * h)) / 3.0);
    EXPECT_LT(column_error(-derivative, phi.col(i)), numerator ? 1e-6 : 1e-4)
        << "theta_" << c.basis[static_cast<std::size_t>(i)].name;
  }
}

// Every instrument's update from theta_init on task data `first` and `second`: theta0 within
// `tolerance` relative, entry by entry, and the fast path's bits.
void expect_recovery(const RigConfig& c, const TaskData& first, const TaskData& second,
                     double tolerance) {
  const LoopModel model = loop_model(c);
  for (Method m : kPaperMethods) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    const Update u = estimate_update(model, est, first, &second);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < c.theta0.size(); ++i) {
      const double relative = std::abs(u.theta_next[i] - c.theta0[i]) / std::abs(c.theta0[i]);
      worst = std::max(worst, relative);
      // m1's Psi r is the weakest correlate of the regressor: its R_N amplifies the rounding most.
      EXPECT_LT(relative, m == Method::kMethod1 ? 500 * tolerance : tolerance)
          << method_name(m) << " theta_" << c.basis[static_cast<std::size_t>(i)].name;
    }
    std::printf("%s: largest relative error of theta_next %.2e\n", method_name(m), worst);
    // prop's bootstrap settles to the rounding of the data, not always to its 1e-10 tolerance
    // when std = 0 leaves only the relative rule: its steps are counted, not required to settle.
    EXPECT_GE(u.bootstrap_steps, 1) << method_name(m);
    EstimatorCache cache;
    const Update fast = estimate_update_fast(model, est, first, &second, cache);
    EXPECT_EQ(fast.theta_next, u.theta_next) << method_name(m);
    EXPECT_EQ(fast.covariance, u.covariance) << method_name(m);
  }
}

TEST(RationalEstimator, NoiseFreeEveryInstrumentRecoversTheta0) {
  // On the rig's loop data: one update from the rigid-body theta_init lands on theta0 within the
  // ~1e-14 m that the loop's long double arithmetic leaves in e at this theta^j, amplified by the
  // conditioning of the weakly excited damping parameters (theta_j, theta_d1). Measured: ls, m2,
  // prop, opt 4.3e-8, m1 2.1e-5 (largest relative error over the five parameters); the second
  // update is within 1e-9 for every instrument, and on exact data the first one is
  // (rational_exactness_test.cpp).
  const RigConfig c = noise_free();
  expect_recovery(c, test::paper_task(c, c.theta_init, 0, 0),
                  test::paper_task(c, c.theta_init, 1, 0), 1e-7);
}

TEST(RationalEstimator, AnUpdateFromTheta0MovesOnlyByTheLoopsRounding) {
  // At theta0 the rig loop's e is its long double rounding alone (1.4e-17 m on a 0.1 m move; 7e-13
  // when the plant ran from B's and A's double coefficients and the controller ran B/A in double),
  // so one update from theta0 steps only 1.7e-13 (ls, m2, prop, opt) and 9.3e-13 (m1) although the
  // damping parameters theta_j, theta_d1 are weakly excited (rms(phi_j theta_j) ~ 3e-6 m against
  // rms(phi_d2 theta_d2) ~ 2e-2 m, condition number 6e6). The bounds: that floor with a margin.
  const RigConfig c = noise_free();
  const LoopModel model = loop_model(c);
  const TaskData first = test::paper_task(c, c.theta0, 0, 0);
  const TaskData second = test::paper_task(c, c.theta0, 1, 0);
  double e_max = 0.0;
  for (double v : first.e) e_max = std::max(e_max, std::abs(v));
  EXPECT_LT(e_max, 1e-15 * 0.1) << "the loop's rounding at theta0";
  for (Method m : kPaperMethods) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    const Update u = estimate_update(model, est, first, &second);
    double worst = 0.0;
    for (Eigen::Index i = 0; i < c.theta0.size(); ++i)
      worst = std::max(worst, std::abs(u.theta_next[i] - c.theta0[i]) / std::abs(c.theta0[i]));
    std::printf("%s: largest relative step from theta0 %.2e\n", method_name(m), worst);
    for (Eigen::Index i = 0; i < c.theta0.size(); ++i)
      EXPECT_LT(std::abs(u.theta_next[i] - c.theta0[i]) / std::abs(c.theta0[i]),
                m == Method::kMethod1 ? 4e-12 : 1e-12)
          << method_name(m) << " theta_" << c.basis[static_cast<std::size_t>(i)].name;
  }
}

TEST(RationalEstimator, TaskWithAnUnstableDenominatorIsRefused) {
  const RigConfig c = noise_free();
  TaskData d = test::paper_task(c, c.theta_init, 0, 0);
  d.theta[4] = -c.theta0[4];
  EXPECT_THROW(estimate_update(loop_model(c), c.estimator, d), UnstableFilterError);
}

}  // namespace
}  // namespace ffrig
