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

const std::vector<Method> kPaperMethods = {Method::kLeastSquares, Method::kMethod1,
                                           Method::kMethod2, Method::kProposed, Method::kOptimal};

RigConfig noise_free() {
  RigConfig c = test::two_mass_setup();
  c.noise.model = NoiseModel::kNone;
  return c;
}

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
  // The double loop's data carry ~1e-8 of rounding (rational_basis_test.cpp).
  EXPECT_LT(column_error(phi * (c.theta0 - c.theta_init), as_vector(d.e)), 1e-8);
}

TEST(RationalEstimator, RegressorIsMinusTheDerivativeOfTheRationalErrorAtTheta0) {
  // Gauss-Newton's linearisation: at theta0, phi_i = -de/dtheta_i, by central differences of the
  // servo error. e is linear in theta_b (a large step is exact); in theta_a the lightly damped
  // A makes the O(h^2) term large, so two steps are combined (Richardson: O(h^4)).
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
      EXPECT_LT(relative, m == Method::kMethod1 ? 100 * tolerance : tolerance)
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
  // On the rig's loop data (double, ~1e-9 of rounding in e: RelationIsExactAwayFromTheta0): one
  // update from the rigid-body theta_init lands on theta0 within that rounding amplified by the
  // conditioning of the weakly excited damping parameters (theta_j, theta_d1). Measured: ls, m2,
  // prop 1.4e-7, opt 3.6e-8, m1 2.3e-5 (largest relative error over the five parameters).
  const RigConfig c = noise_free();
  expect_recovery(c, test::paper_task(c, c.theta_init, 0, 0),
                  test::paper_task(c, c.theta_init, 1, 0), 1e-6);
}

TEST(RationalEstimator, TaskWithAnUnstableDenominatorIsRefused) {
  const RigConfig c = noise_free();
  TaskData d = test::paper_task(c, c.theta_init, 0, 0);
  d.theta[4] = -c.theta0[4];
  EXPECT_THROW(estimate_update(loop_model(c), c.estimator, d), UnstableFilterError);
}

}  // namespace
}  // namespace ffrig
