#include "iv_steps.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <utility>

namespace ffrig::internal {

double column_scaled_rcond(Eigen::MatrixXd z) {
  for (Eigen::Index c = 0; c < z.cols(); ++c) {
    const double norm = z.col(c).norm();
    if (norm > 0.0) z.col(c) /= norm;
  }
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(z).singularValues();
  return sv.size() == 0 || sv[0] <= 0.0 ? 0.0 : sv[sv.size() - 1] / sv[0];
}

Eigen::MatrixXd better_conditioned(Eigen::MatrixXd preferred, Eigen::MatrixXd fallback) {
  return column_scaled_rcond(preferred) >= column_scaled_rcond(fallback) ? std::move(preferred)
                                                                         : std::move(fallback);
}

Update started_update(const EstimatorConfig& config, const Instrument& instrument,
                      const TaskData& task, const TaskData* second) {
  Update u;
  u.method = config.method;
  u.task = task.task;
  if (instrument.tasks == 2) u.second_task = second->task;
  u.theta_prev = task.theta;
  u.samples = static_cast<long>(task.samples());
  u.bootstrap_steps = 1;
  u.bootstrap_converged = !instrument.bootstrapped;
  return u;
}

IvSolution bootstrapped_solve(
    const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& instrument_at,
    const Eigen::MatrixXd& phi, const Eigen::VectorXd& e, const EstimatorConfig& config,
    const Instrument& instrument, const std::vector<std::string>& names,
    const Eigen::VectorXd& theta, Update& u, Eigen::MatrixXd& z, double& change) {
  z = instrument_at(theta);
  IvSolution s = solve_iv(z, phi, e, config.weighting, config.max_condition_number, names);
  change = INFINITY;
  while (instrument.bootstrapped && u.bootstrap_steps < config.bootstrap_max_steps) {
    const Eigen::VectorXd theta_b = theta + s.delta;
    z = instrument_at(theta_b);
    IvSolution next = solve_iv(z, phi, e, config.weighting, config.max_condition_number, names);
    ++u.bootstrap_steps;
    change = bootstrap_change(theta, s.delta, next.delta, next.covariance.diagonal().cwiseSqrt());
    s = std::move(next);
    if (change <= config.bootstrap_tolerance) {
      u.bootstrap_converged = true;
      break;
    }
  }
  return s;
}

void refine_solution(IvSolution& s, const Eigen::MatrixXd& z, const Eigen::MatrixXd& phi,
                     const Eigen::VectorXd& e, int steps) {
  const auto n = static_cast<std::size_t>(phi.rows());
  const auto residual = [&] {
    Eigen::VectorXd r(phi.rows());
    for (Eigen::Index k = 0; k < phi.rows(); ++k) {
      double v = e[k];
      for (Eigen::Index i = 0; i < phi.cols(); ++i) v -= phi(k, i) * s.delta[i];
      r[k] = v;
    }
    return r;
  };
  Eigen::VectorXd r = residual();
  for (int step = 0; step < steps; ++step) {
    Eigen::VectorXd zr(z.cols());
    for (Eigen::Index c = 0; c < z.cols(); ++c)
      zr[c] = interleaved_sum(z.col(c).data(), r.data(), n);
    s.delta += s.gain * zr;
    r = residual();
  }
  s.residual_rms = std::sqrt(interleaved_sum(r.data(), r.data(), n) / static_cast<double>(n));
}

Eigen::MatrixXd iv_gain(const Eigen::MatrixXd& R, const Eigen::MatrixXd& weighting) {
  const Eigen::Index nz = R.rows();
  if (nz == R.cols()) return R.inverse();
  const Eigen::MatrixXd W =
      weighting.size() == 0 ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(nz, nz)) : weighting;
  const Eigen::MatrixXd RtW = R.transpose() * W;
  return (RtW * R).ldlt().solve(RtW);
}

Eigen::VectorXd off_regressor(const Eigen::MatrixXd& phi, const Eigen::VectorXd& r,
                              Eigen::Index& rank) {
  Eigen::VectorXd scale = phi.colwise().norm().transpose();
  for (Eigen::Index i = 0; i < scale.size(); ++i) scale[i] = scale[i] > 0.0 ? 1.0 / scale[i] : 0.0;
  const Eigen::MatrixXd scaled = phi * scale.asDiagonal();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
  rank = qr.rank();
  return r - scaled * qr.solve(r);
}

}  // namespace ffrig::internal
