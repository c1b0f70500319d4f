#include "ffrig/rational_theory.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "ffrig/filter.hpp"
#include "ffrig/rational_estimator.hpp"
#include "iv_steps.hpp"

namespace ffrig {

std::string rational_theory_unavailable(Method method) {
  if (method == Method::kLeastSquares)
    return "ls: z = phi is correlated with the noise, its estimate is biased (as in the paper)";
  if (method == Method::kMethod2)
    return "m2: its instrument carries the second task's noise through 1/A and the denominator "
           "functions, whose covariance term is not derived for a rational basis";
  if (method == Method::kMethod1 || method == Method::kProposed || method == Method::kOptimal)
    return "";
  return std::string(method_name(method)) + ": no rational form of this instrument";
}

std::optional<Eigen::MatrixXd> rational_asymptotic_covariance(Method method, const LoopModel& model,
                                                              const std::vector<double>& r,
                                                              double lambda, const TheoryPoint& at,
                                                              const TheorySettings& settings) {
  if (!rational_theory_unavailable(method).empty()) return std::nullopt;
  const std::size_t n = r.size();
  const double N = static_cast<double>(n);
  const auto nt = static_cast<Eigen::Index>(model.basis.size());
  if (settings.noise == NoiseModel::kNone) return Eigen::MatrixXd(Eigen::MatrixXd::Zero(nt, nt));

  // The noise-free regressor and the instrument's noise-free limit (r only: no noise).
  std::vector<double> spr, sr;
  filter_signal_delta_into(process_sensitivity(model), r, spr);
  filter_signal_delta_into(TransferFunction().feedback(model.true_plant->series(model.feedback)), r,
                           sr);
  const Eigen::MatrixXd phi_r = rational_columns(model.basis, at.theta_task, spr, sr);
  TaskData task;
  task.theta = at.theta_task;
  task.r = r;
  const Eigen::MatrixXd z =
      with_lags(rational_instrument(model, method, task, nullptr, phi_r, at.theta_instrument),
                settings.instrument_lags);
  const Eigen::Index nz = z.cols();
  const Eigen::MatrixXd l_phi = prefiltered(settings.prefilter, phi_r);
  const Eigen::MatrixXd R = z.transpose() * l_phi;
  const Eigen::MatrixXd K = internal::iv_gain(R, settings.weighting);

  // The estimator's residual filter with theta_limit for theta0 (theta_task if not given).
  EstimatorConfig est;
  est.prefilter = settings.prefilter;
  est.noise_model = settings.noise;
  if (settings.noise == NoiseModel::kColoured) est.noise_filter = settings.h;
  const Eigen::VectorXd limit = at.theta_limit.size() == 0 ? at.theta_task : at.theta_limit;
  const TransferFunction h = rational_residual_filter(model, est, at.theta_task, limit);
  Eigen::MatrixXd hz(static_cast<Eigen::Index>(n), nz);
  std::vector<double> x(n), hx;
  for (Eigen::Index c = 0; c < nz; ++c) {
    for (std::size_t k = 0; k < n; ++k) x[k] = z(static_cast<Eigen::Index>(n - 1 - k), c);
    filter_signal_delta_into(h, x, hx);
    hz.col(c) = Eigen::Map<const Eigen::VectorXd>(hx.data(), static_cast<Eigen::Index>(n));
  }
  return Eigen::MatrixXd(N * lambda * lambda * K * (hz.transpose() * hz) * K.transpose());
}

}  // namespace ffrig
