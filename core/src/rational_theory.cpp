#include "ffrig/rational_theory.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <fmt/format.h>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rational_estimator.hpp"
#include "iv_steps.hpp"
#include "second_task_noise.hpp"

namespace ffrig {

std::string rational_theory_unavailable(Method method) {
  if (method == Method::kLeastSquares)
    return "ls: z = phi is correlated with the noise, its estimate is biased (as in the paper)";
  if (method == Method::kMethod1 || method == Method::kMethod2 || method == Method::kProposed ||
      method == Method::kOptimal)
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

  // The noise-free regressor: the loop's own noise-free task through the estimator's regressor
  // (theory.hpp, TheoryPoint::noise_free_task), else from S P r and S r.
  Eigen::MatrixXd phi_r;
  if (at.noise_free_task) {
    const TaskData& loop = *at.noise_free_task;
    if (loop.r.size() != n || loop.theta != at.theta_task)
      throw ConfigError(fmt::format(
          "rational theory: the noise-free task has {} samples (the reference {}) and must run "
          "at theta_task",
          loop.r.size(), n));
    phi_r = rational_regressor(model, loop);
  } else {
    std::vector<double> spr, sr;
    filter_signal_delta_into(process_sensitivity(model), r, spr);
    filter_signal_delta_into(TransferFunction().feedback(model.true_plant->series(model.feedback)),
                             r, sr);
    phi_r = rational_columns(model.basis, at.theta_task, spr, sr);
  }
  // The instrument's noise-free limit (r only: no noise); m2's is the second task's noise-free
  // regressor, phi_r itself (the same theta^j), its noise added below.
  TaskData task;
  task.theta = at.theta_task;
  task.r = r;
  const bool m2 = method == Method::kMethod2;
  const Eigen::MatrixXd z = with_lags(
      m2 ? phi_r : rational_instrument(model, method, task, nullptr, phi_r, at.theta_instrument),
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
  if (!m2) return Eigen::MatrixXd(N * lambda * lambda * K * (hz.transpose() * hz) * K.transpose());

  // m2: the second task's regressor is phi_r + k eps_2, k its columns on the noise alone (y = S H
  // eps_2, e = -y; rational_regressor is linear in y and e), the term of theory.cpp with this k.
  const std::optional<TransferFunction> sh = internal::output_noise_filter(model, settings);
  const auto h_of = [&](const std::vector<double>& in) {
    std::vector<double> out;
    filter_signal_delta_into(h, in, out);
    return out;
  };
  TaskData noise = task;
  const Eigen::MatrixXd ql = internal::second_task_noise_lags(
      n, settings.instrument_lags, h_of, [&](const std::vector<double>& in) {
        filter_signal_delta_into(*sh, in, noise.y);
        noise.e.resize(noise.y.size());
        for (std::size_t k = 0; k < noise.y.size(); ++k) noise.e[k] = -noise.y[k];
        return rational_regressor(model, noise);
      });
  const Eigen::MatrixXd S = lambda * lambda * (hz.transpose() * hz) +
                            N * lambda * lambda * lambda * lambda * ql.transpose() * ql;
  return Eigen::MatrixXd(N * K * S * K.transpose());
}

}  // namespace ffrig
