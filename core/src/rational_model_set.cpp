// The model-set tests of a rational update (rational_model_set.hpp).
#include "ffrig/rational_model_set.hpp"

#include <fmt/format.h>

#include <Eigen/QR>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/residual_diagnostics.hpp"
#include "ffrig/residual_whitening.hpp"

namespace ffrig {
namespace {

// (B / A)(theta) x from rest, extended precision (A's roots are the anti-resonance's, next to
// the unit circle).
std::vector<double> cff_applied_to(const Basis& basis, const Eigen::VectorXd& theta,
                                   const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_extended_into(basis.cff(theta), x, out);
  return out;
}

Eigen::Map<const Eigen::VectorXd> as_vector(const std::vector<double>& x) {
  return {x.data(), static_cast<Eigen::Index>(x.size())};
}

// w less its least-squares part along Q_A [psi_i y_m, phi_k u_m] (columns scaled to unit RMS).
std::vector<double> projected(const Basis& basis, const TransferFunction& q,
                              const std::vector<double>& w, const std::vector<double>& y_m,
                              const std::vector<double>& u_m) {
  const auto nb = static_cast<Eigen::Index>(basis.numerator_size());
  const auto na = static_cast<Eigen::Index>(basis.denominator_size());
  const auto N = static_cast<Eigen::Index>(w.size());
  Eigen::MatrixXd raw(N, nb + na);
  raw.leftCols(nb) = basis_applied(basis, y_m);
  raw.rightCols(na) = basis_applied(Basis(basis.denominator()), u_m);
  Eigen::MatrixXd b(N, raw.cols());
  std::vector<double> column(w.size()), filtered;
  for (Eigen::Index c = 0; c < raw.cols(); ++c) {
    Eigen::Map<Eigen::VectorXd>(column.data(), N) = raw.col(c);
    filter_signal_delta_into(q, column, filtered);
    b.col(c) = as_vector(filtered);
  }
  const Eigen::VectorXd scale = column_rms(b);
  for (Eigen::Index c = 0; c < b.cols(); ++c)
    if (scale[c] > 0.0) b.col(c) /= scale[c];
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(b);
  const Eigen::VectorXd beta = qr.solve(as_vector(w));
  std::vector<double> out(w.size());
  Eigen::Map<Eigen::VectorXd>(out.data(), N) = as_vector(w) - b * beta;
  return out;
}

}  // namespace

TransferFunction rational_whitening_filter(const LoopModel& model, NoiseModel noise_model,
                                           const TransferFunction& noise_filter,
                                           const Eigen::VectorXd& theta_next) {
  if (!sensitivity_coloured(noise_model)) {
    // Dc / (Nc A1 + Dc B1): g1 = Dc A1 / (Nc A1 + Dc B1) without A1; g1 checks its poles.
    inverse_loop_filter(model, theta_next);
    const Polynomial& dc = model.feedback.den();
    return TransferFunction(dc,
                            model.feedback.num() * model.basis.denominator_polynomial(theta_next) +
                                dc * model.basis.numerator_polynomial(theta_next));
  }
  const TransferFunction h =
      noise_model == NoiseModel::kColoured ? noise_filter : TransferFunction{};
  return inverse_feedforward_numerator(model.basis.numerator_polynomial(theta_next), h);
}

std::vector<double> rational_whitened_residual(const LoopModel& model, NoiseModel noise_model,
                                               const TransferFunction& noise_filter,
                                               const TaskData& task, const Eigen::VectorXd& delta) {
  const Basis& basis = model.basis;
  const Basis phi(basis.denominator());
  const auto nb = static_cast<Eigen::Index>(basis.numerator_size());
  const auto na = static_cast<Eigen::Index>(basis.denominator_size());
  const Eigen::VectorXd theta_next = task.theta + delta;
  const TransferFunction q =
      rational_whitening_filter(model, noise_model, noise_filter, theta_next);
  const std::size_t n = task.samples();
  const auto N = static_cast<Eigen::Index>(n);

  // u = Cfb e + F^j r recomputed (TaskData::u may be absent), then s = A1 u - B1 y and w = Q_A s.
  std::vector<double> u, w;
  filter_signal_delta_into(model.feedback, task.e, u);
  const std::vector<double> fj_r = cff_applied_to(basis, task.theta, task.r);
  for (std::size_t k = 0; k < n; ++k) u[k] += fj_r[k];
  std::vector<double> s(n);
  Eigen::Map<Eigen::VectorXd>(s.data(), N) = as_vector(u) +
                                             basis_applied(phi, u) * theta_next.tail(na) -
                                             basis_applied(basis, task.y) * theta_next.head(nb);
  filter_signal_delta_into(q, s, w);

  // B = Q_A [psi_i y_m, phi_k u_m] first from the model's reference-driven signals (header).
  const std::vector<double> f1_r = cff_applied_to(basis, theta_next, task.r);
  std::vector<double> diff(n), g1_diff;
  for (std::size_t k = 0; k < n; ++k) diff[k] = f1_r[k] - fj_r[k];
  filter_signal_delta_into(inverse_loop_filter(model, theta_next), diff, g1_diff);
  std::vector<double> y_m(n);
  for (std::size_t k = 0; k < n; ++k) y_m[k] = task.r[k] - g1_diff[k];
  std::vector<double> u_m = cff_applied_to(basis, theta_next, y_m);
  const std::vector<double> first = projected(basis, q, w, y_m, u_m);
  // Then from the plant's noise-free input and output estimated with eps ~ -first: with them
  // w + eps is exactly affine in theta^{j+1} - theta0 (header), so what the first pass leaves
  // (the noise-driven part of y and u times the estimate's error, coloured near the
  // anti-resonance) goes too.
  std::vector<double> out_noise, in_noise;
  std::vector<double> eps_hat(n);
  for (std::size_t k = 0; k < n; ++k) eps_hat[k] = -first[k];
  if (sensitivity_coloured(noise_model)) {
    filter_signal_delta_into(
        noise_model == NoiseModel::kColoured ? noise_filter : TransferFunction{}, eps_hat,
        out_noise);
    in_noise.assign(n, 0.0);
  } else {
    out_noise = eps_hat;
    filter_signal_delta_into(model.feedback, eps_hat, in_noise);
  }
  for (std::size_t k = 0; k < n; ++k) {
    y_m[k] = task.y[k] - out_noise[k];
    u_m[k] = u[k] + in_noise[k];
  }
  return projected(basis, q, w, y_m, u_m);
}

NoiseColour analyse_rational_model_set(const LoopModel& model, const EstimatorConfig& config,
                                       const Instrument& instrument, const TaskData& task,
                                       const Eigen::VectorXd& delta, const Eigen::MatrixXd& z,
                                       Update& u) {
  if (config.noise_max_order == 0 && !config.diagnostics.enabled) return NoiseColour{};
  NoiseColour colour;
  // The covariance's AR colour, fitted as for a polynomial basis (model_set_analysis.cpp) on
  // the residual whitened by S H = 1: in the model set that is -c eps, c the noise's colour
  // whatever is stated (the lag window only where the covariance uses it, estimator.hpp).
  const bool stated_colour = sensitivity_coloured(config.noise_model);
  std::vector<double> eps_hat;
  if (config.noise_max_order > 0) {
    try {
      eps_hat = rational_whitened_residual(model, NoiseModel::kInverseSensitivity,
                                           TransferFunction{}, task, delta);
    } catch (const Error& e) {
      u.warnings.push_back(
          fmt::format("{}: model set: no residual analysis and the S H = 1 covariance: {}",
                      instrument.name, e.what()));
      return NoiseColour{};
    }
    colour = fit_noise_colour(eps_hat.data(), eps_hat.size(), config.noise_max_order,
                              stated_colour ? 0 : config.covariance_lag_window);
    u.noise_order = colour.order();
  }
  if (!config.diagnostics.enabled) return colour;
  std::vector<double> w;
  try {
    // With S H = 1 stated the tests' residual is the one just fitted.
    w = !stated_colour && !eps_hat.empty()
            ? std::move(eps_hat)
            : rational_whitened_residual(model, config.noise_model, config.noise_filter, task,
                                         delta);
  } catch (const Error& e) {
    u.warnings.push_back(
        fmt::format("{}: model set: no residual analysis: {}", instrument.name, e.what()));
    return colour;
  }
  // The polynomial basis' advice ("may need a rational basis") is left out: this one is.
  u.diagnostics = diagnose_residual(w, z, task.r, model.basis.names(), config.diagnostics,
                                    instrument.name, u.warnings);
  return colour;
}

}  // namespace ffrig
