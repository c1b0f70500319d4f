// The rational estimator (rational_estimator.hpp): its relation against the simulated loop and a
// numerical derivative of the rational error, and noise-free recovery of theta0 by every
// instrument.
#include "ffrig/rational_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "ffrig/batched_estimator.hpp"
#include "ffrig/errors.hpp"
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
  EXPECT_LT(column_error(phi * (c.theta0 - c.theta_init), as_vector(d.e)), 1e-9);
}

TEST(RationalEstimator, RegressorIsMinusTheDerivativeOfTheRationalErrorAtTheta0) {
  // Gauss-Newton's linearisation: at theta0, phi_i = -de/dtheta_i, by central differences of the
  // servo error of the simulated loop.
  const RigConfig c = noise_free();
  const Eigen::MatrixXd phi =
      rational_regressor(loop_model(c), test::paper_task(c, c.theta0, 0, 0));
  for (Eigen::Index i = 0; i < c.theta0.size(); ++i) {
    const double h = 1e-4 * std::abs(c.theta0[i]);
    Eigen::VectorXd up = c.theta0, down = c.theta0;
    up[i] += h;
    down[i] -= h;
    const Eigen::VectorXd derivative = (as_vector(test::paper_task(c, up, 0, 0).e) -
                                        as_vector(test::paper_task(c, down, 0, 0).e)) /
                                       (2.0 * h);
    EXPECT_LT(column_error(-derivative, phi.col(i)), 1e-6)
        << "theta_" << c.basis[static_cast<std::size_t>(i)].name;
  }
}

TEST(RationalEstimator, NoiseFreeEveryInstrumentRecoversTheta0) {
  const RigConfig c = noise_free();
  const LoopModel model = loop_model(c);
  const TaskData first = test::paper_task(c, c.theta_init, 0, 0);
  const TaskData second = test::paper_task(c, c.theta_init, 1, 0);
  for (Method m : kPaperMethods) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    const Update u = estimate_update(model, est, first, &second);
    for (Eigen::Index i = 0; i < c.theta0.size(); ++i)
      EXPECT_LT(std::abs(u.theta_next[i] - c.theta0[i]), 1e-9 * std::abs(c.theta0[i]))
          << method_name(m) << " theta_" << c.basis[static_cast<std::size_t>(i)].name;
    EXPECT_TRUE(u.bootstrap_converged) << method_name(m);
    // The fast path gives the reference's bits.
    EstimatorCache cache;
    const Update fast = estimate_update_fast(model, est, first, &second, cache);
    EXPECT_EQ(fast.theta_next, u.theta_next) << method_name(m);
    EXPECT_EQ(fast.covariance, u.covariance) << method_name(m);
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
