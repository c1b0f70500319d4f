// The Monte Carlo spread of a multi-axis update over m realizations: each parameter's coverage
// of theta0 by the update's 95 % interval and the MC std of theta^{j+1} (the coverage tests of
// mimo_coverage_test.cpp and mimo_rational_coverage_test.cpp).
#pragma once

#include <Eigen/Core>

#include "ffrig/mimo_estimator.hpp"

namespace ffrig::test {

struct Spread {
  Eigen::VectorXd coverage, mc_std;
  Eigen::VectorXd mean_std;               ///< the updates' own std, averaged over the realizations
  Eigen::VectorXd lambda_hat;             ///< each axis's lambda^, averaged
  Eigen::VectorXd error_std_correlation;  ///< of |theta^{j+1} - theta0| with the update's std
};

/// `task(theta, task id, realization)` runs one task of the stage.
template <typename TaskFn>
Spread mimo_spread(const MimoLoopModel& model, const Eigen::VectorXd& theta0, Method method,
                   const Eigen::VectorXd& theta, int m, TaskFn task) {
  EstimatorConfig est;
  est.method = method;
  const Eigen::Index n = theta.size();
  Eigen::MatrixXd th(m, n), covered(m, n), stds(m, n);
  Eigen::VectorXd lambda_sum;
  for (int l = 0; l < m; ++l) {
    const auto realization = static_cast<std::uint64_t>(l);
    const MimoTaskData tasks[] = {task(theta, 0, realization), task(theta, 1, realization)};
    const MimoUpdate mu = estimate_mimo_update(model, est, tasks[0], &tasks[1]);
    const Update& u = mu.update;
    th.row(l) = u.theta_next.transpose();
    stds.row(l) = u.std.transpose();
    const Eigen::Map<const Eigen::VectorXd> lh(mu.lambda_hat.data(),
                                               static_cast<Eigen::Index>(mu.lambda_hat.size()));
    lambda_sum = l == 0 ? Eigen::VectorXd(lh) : Eigen::VectorXd(lambda_sum + lh);
    covered.row(l) =
        ((u.ci95_low.array() <= theta0.array()) && (theta0.array() <= u.ci95_high.array()))
            .cast<double>()
            .transpose();
  }
  Spread s;
  s.coverage = covered.colwise().mean().transpose();
  s.mean_std = stds.colwise().mean().transpose();
  s.lambda_hat = lambda_sum / m;
  const Eigen::MatrixXd err = (th.rowwise() - theta0.transpose()).cwiseAbs();
  const Eigen::MatrixXd de = err.rowwise() - err.colwise().mean();
  const Eigen::MatrixXd ds = stds.rowwise() - stds.colwise().mean();
  s.error_std_correlation = (de.cwiseProduct(ds).colwise().sum().array() /
                             (de.colwise().norm().array() * ds.colwise().norm().array()))
                                .transpose();
  const Eigen::RowVectorXd mean = th.colwise().mean();
  s.mc_std = ((th.rowwise() - mean).colwise().squaredNorm() / (m - 1)).cwiseSqrt().transpose();
  return s;
}

}  // namespace ffrig::test
