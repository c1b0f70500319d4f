// The Monte Carlo spread of a multi-axis update over m realizations: each parameter's coverage
// of theta0 by the update's 95 % interval and the MC std of theta^{j+1} (the coverage tests of
// mimo_coverage_test.cpp and mimo_rational_coverage_test.cpp).
#pragma once

#include <Eigen/Core>

#include "ffrig/mimo_estimator.hpp"

namespace ffrig::test {

struct Spread {
  Eigen::VectorXd coverage, mc_std;
};

/// `task(theta, task id, realization)` runs one task of the stage.
template <typename TaskFn>
Spread mimo_spread(const MimoLoopModel& model, const Eigen::VectorXd& theta0, Method method,
                   const Eigen::VectorXd& theta, int m, TaskFn task) {
  EstimatorConfig est;
  est.method = method;
  const Eigen::Index n = theta.size();
  Eigen::MatrixXd th(m, n), covered(m, n);
  for (int l = 0; l < m; ++l) {
    const auto realization = static_cast<std::uint64_t>(l);
    const MimoTaskData tasks[] = {task(theta, 0, realization), task(theta, 1, realization)};
    const Update u = estimate_mimo_update(model, est, tasks[0], &tasks[1]).update;
    th.row(l) = u.theta_next.transpose();
    covered.row(l) =
        ((u.ci95_low.array() <= theta0.array()) && (theta0.array() <= u.ci95_high.array()))
            .cast<double>()
            .transpose();
  }
  Spread s;
  s.coverage = covered.colwise().mean().transpose();
  const Eigen::RowVectorXd mean = th.colwise().mean();
  s.mc_std = ((th.rowwise() - mean).colwise().squaredNorm() / (m - 1)).cwiseSqrt().transpose();
  return s;
}

}  // namespace ffrig::test
