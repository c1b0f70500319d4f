#include "ffrig/theory.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>

#include "ffrig/filter.hpp"
#include "ffrig/rational_theory.hpp"
#include "iv_steps.hpp"
#include "second_task_noise.hpp"

namespace ffrig {

std::optional<Eigen::MatrixXd> asymptotic_covariance(Method method, const LoopModel& model,
                                                     const std::vector<double>& r, double lambda,
                                                     const TheoryPoint& at,
                                                     const TheorySettings& settings) {
  // Cff = B/A: its own regressor, instruments and residual filter (rational_theory.hpp).
  if (model.basis.rational())
    return rational_asymptotic_covariance(method, model, r, lambda, at, settings);
  const Instrument& ins = instrument(method);
  if (!ins.has_theory()) return std::nullopt;
  const std::size_t n = r.size();
  const double N = static_cast<double>(n);
  const auto nt = static_cast<Eigen::Index>(model.basis.size());
  const TransferFunction g_task = inverse_loop_filter(model, at.theta_task);
  // phi_r = Psi (Cfb + Cff^j)^-1 S P (Cfb + Cff^j) r = Psi S P r, whatever theta^j.
  const bool given =
      at.phi_r && at.phi_r->rows() == static_cast<Eigen::Index>(n) && at.phi_r->cols() == nt;
  const Eigen::MatrixXd formed =
      given ? Eigen::MatrixXd() : basis_filtered(model.basis, process_sensitivity(model), r);
  const Eigen::MatrixXd& phi_r = given ? *at.phi_r : formed;
  // The instrument's noise-free limit, as its row of the table forms it.
  const Eigen::MatrixXd z =
      with_lags(ins.theory.z({model, r, phi_r, at.theta_task, at.theta_instrument}),
                settings.instrument_lags);
  const auto nz = z.cols();
  const std::optional<TransferFunction> sh = internal::output_noise_filter(model, settings);
  if (!sh) return Eigen::MatrixXd(Eigen::MatrixXd::Zero(nt, nt));

  // L phi_r and K = (R^T W R)^-1 R^T W with R = sum z^T L phi_r.
  Eigen::MatrixXd l_phi = phi_r;
  for (Eigen::Index c = 0; c < nt; ++c) {
    const std::vector<double> col(phi_r.col(c).data(), phi_r.col(c).data() + n);
    l_phi.col(c) = Eigen::Map<const Eigen::VectorXd>(
        filter_signal_extended(settings.prefilter, col).data(), static_cast<Eigen::Index>(n));
  }
  const Eigen::MatrixXd R = z.transpose() * l_phi;
  const Eigen::MatrixXd K = internal::iv_gain(R, settings.weighting);

  // h = L G_* S H on a signal: L S H x, then + Psi delta_* g_task (L S H x).
  const Eigen::VectorXd delta = at.theta_limit.size() == 0
                                    ? Eigen::VectorXd(Eigen::VectorXd::Zero(nt))
                                    : Eigen::VectorXd(at.theta_limit - at.theta_task);
  const TransferFunction lsh = settings.prefilter.series(*sh);
  auto h_of = [&](const std::vector<double>& x) {
    std::vector<double> out;
    residual_filter_applied(model.basis, g_task, lsh, delta, x, out);
    return out;
  };

  // sum_s w w^T: h on every instrument column reversed in time.
  Eigen::MatrixXd hz(static_cast<Eigen::Index>(n), nz);
  for (Eigen::Index c = 0; c < nz; ++c)
    hz.col(c) = Eigen::Map<const Eigen::VectorXd>(
        h_of(internal::time_reversed(z.col(c).data(), n)).data(), static_cast<Eigen::Index>(n));
  Eigen::MatrixXd S = lambda * lambda * hz.transpose() * hz;

  if (ins.theory.second_task_noise) {
    // The second task's instrument noise z_n = k eps_2, k = Psi g_task S H (column i).
    const Eigen::MatrixXd ql = internal::second_task_noise_lags(
        n, settings.instrument_lags, h_of, [&](const std::vector<double>& x) {
          std::vector<double> sh_x;
          filter_signal_delta_into(*sh, x, sh_x);
          return basis_filtered(model.basis, g_task, sh_x);
        });
    S += N * lambda * lambda * lambda * lambda * ql.transpose() * ql;
  }
  return Eigen::MatrixXd(N * K * S * K.transpose());
}

}  // namespace ffrig
