#include "ffrig/theory.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>

#include "ffrig/filter.hpp"
#include "ffrig/rational_theory.hpp"
#include "iv_steps.hpp"

namespace ffrig {

namespace {

std::vector<double> reversed(const double* x, std::size_t n) {
  std::vector<double> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = x[n - 1 - k];
  return out;
}

// The noise part of y per unit eps: S H (1 for S H = 1).
std::optional<TransferFunction> noise_filter(const LoopModel& model, const TheorySettings& s) {
  switch (s.noise) {
    case NoiseModel::kNone:
      return std::nullopt;
    case NoiseModel::kInverseSensitivity:
      return TransferFunction();
    case NoiseModel::kWhite:
      return TransferFunction().feedback(model.true_plant->series(model.feedback));
    case NoiseModel::kColoured:
      return TransferFunction().feedback(model.true_plant->series(model.feedback)).series(s.h);
  }
  return TransferFunction();
}

}  // namespace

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
  const Eigen::MatrixXd phi_r = basis_filtered(model.basis, process_sensitivity(model), r);
  // The instrument's noise-free limit, as its row of the table forms it.
  const Eigen::MatrixXd z =
      with_lags(ins.theory.z({model, r, phi_r, at.theta_task, at.theta_instrument}),
                settings.instrument_lags);
  const auto nz = z.cols();
  const std::optional<TransferFunction> sh = noise_filter(model, settings);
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
    hz.col(c) = Eigen::Map<const Eigen::VectorXd>(h_of(reversed(z.col(c).data(), n)).data(),
                                                  static_cast<Eigen::Index>(n));
  Eigen::MatrixXd S = lambda * lambda * hz.transpose() * hz;

  if (ins.theory.second_task_noise) {
    // The second task's instrument noise z_n = k eps_2, k = Psi g_task S H (column i). With
    // w_n = z_n through the adjoint of h: E sum_s w_n w_n^T ~ N lambda^2 sum_d q(d) q(d)^T,
    // q(d) = sum_tau h(tau) k(tau + d): for d >= 0 k reversed through h; for d = -m < 0 h
    // reversed through k.
    std::vector<double> impulse(n, 0.0);
    impulse[0] = 1.0;
    const std::vector<double> h = h_of(impulse);
    std::vector<double> sh_impulse;
    filter_signal_delta_into(*sh, impulse, sh_impulse);
    const Eigen::MatrixXd k = basis_filtered(model.basis, g_task, sh_impulse);  // n x nt
    const std::vector<double> h_rev = reversed(h.data(), n);
    std::vector<double> sh_h_rev;
    filter_signal_delta_into(*sh, h_rev, sh_h_rev);
    const Eigen::MatrixXd k_on_h_rev = basis_filtered(model.basis, g_task, sh_h_rev);
    // Row n - 1 + d holds q(d), d = -(n - 1) .. n - 1.
    Eigen::MatrixXd q(2 * static_cast<Eigen::Index>(n) - 1, nt);
    for (Eigen::Index i = 0; i < nt; ++i) {
      const std::vector<double> qi = h_of(reversed(k.col(i).data(), n));  // reversed q(d >= 0)
      for (std::size_t d = 0; d < n; ++d)
        q(static_cast<Eigen::Index>(n - 1 + d), i) = qi[n - 1 - d];
      for (std::size_t m = 1; m < n; ++m)  // q(-m) = sum_s k(s) h(s + m)
        q(static_cast<Eigen::Index>(n - 1 - m), i) =
            k_on_h_rev(static_cast<Eigen::Index>(n - 1 - m), i);
    }
    // Lags of the instrument are delayed copies of its columns: q of lag l is q shifted by l.
    Eigen::MatrixXd ql = Eigen::MatrixXd::Zero(q.rows() + settings.instrument_lags, nz);
    for (int l = 0; l <= settings.instrument_lags; ++l) ql.block(l, l * nt, q.rows(), nt) = q;
    S += N * lambda * lambda * lambda * lambda * ql.transpose() * ql;
  }
  return Eigen::MatrixXd(N * K * S * K.transpose());
}

}  // namespace ffrig
