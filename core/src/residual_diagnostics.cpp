// Residual analysis of one update (residual_diagnostics.hpp).
#include "ffrig/residual_diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>

#include <Eigen/QR>

#include "ffrig/estimator.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/lagged_products.hpp"
#include "ffrig/robust_covariance.hpp"

namespace ffrig {

namespace {

// z_{1 - alpha / (2 k)}: the two-sided Bonferroni bound for k normal statistics.
double bonferroni_bound(double alpha, double k) {
  return boost::math::quantile(boost::math::complement(boost::math::normal(), alpha / (2.0 * k)));
}

// max over tau in 0..lags of |sum_t eta(t) x(t - tau)| / (sigma ||x(. - tau)||); its lag.
// `products` is scratch for the lagged sums (lagged_products: every lag in one pass).
double max_normalised_xcorr(const std::vector<double>& eta, double sigma, const double* x,
                            std::size_t n, int lags, Eigen::Index& at,
                            std::vector<double>& products) {
  double best = 0.0;
  at = 0;
  if (n == 0 || lags < 0) return best;
  const int top = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(lags), n - 1));
  products.resize(static_cast<std::size_t>(top) + 1);
  lagged_products(eta.data(), x, n, top, products.data());
  double tail_energy = 0.0;  // sum_{t < n - tau} x(t)^2, built down from tau = 0
  for (std::size_t t = 0; t < n; ++t) tail_energy += x[t] * x[t];
  for (int l = 0; l <= top; ++l) {
    const auto lag = static_cast<std::size_t>(l);
    if (lag > 0) tail_energy -= x[n - lag] * x[n - lag];
    if (!(tail_energy > 0.0)) break;
    const double v = std::abs(products[lag]) / (sigma * std::sqrt(tail_energy));
    if (v > best) best = v, at = l;
  }
  return best;
}

std::string column_label(const std::vector<std::string>& names, Eigen::Index c) {
  if (names.empty()) return std::to_string(c);
  const auto n = static_cast<Eigen::Index>(names.size());
  const std::string base = "psi_" + names[static_cast<std::size_t>(c % n)] + " r";
  return c < n ? base : fmt::format("{} (lag {})", base, c / n);
}

}  // namespace

std::vector<double> model_set_output_error(const LoopModel& model, const TaskData& task,
                                           const Eigen::VectorXd& delta) {
  const TransferFunction g_next = inverse_loop_filter(model, task.theta + delta);
  // Scratch of the N-row signals, reused from update to update (the same arithmetic as fresh
  // ones; allocating and freeing them cost more than the arithmetic).
  thread_local std::vector<double> w;
  thread_local Eigen::MatrixXd Ws;
  thread_local Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
  filter_signal_delta_into(g_next, task.r, w);
  basis_applied_into(model.basis, w.data(), w.size(), Ws);
  const Eigen::Map<const Eigen::VectorXd> e(task.e.data(),
                                            static_cast<Eigen::Index>(task.e.size()));
  // e - W beta with beta the least-squares fit of e on W (columns scaled to unit RMS first:
  // they differ by orders of magnitude); W delta is a point of that span, so this is eps_hat
  // less its part along W.
  const Eigen::VectorXd s = column_rms(Ws);
  for (Eigen::Index c = 0; c < Ws.cols(); ++c)
    if (s[c] > 0.0) Ws.col(c) /= s[c];
  qr.compute(Ws);
  const Eigen::VectorXd beta = qr.solve(e);
  std::vector<double> out(task.e.size());
  Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size())) = e - Ws * beta;
  return out;
}

ModelSetDiagnostics diagnose_residual(const std::vector<double>& w, const Eigen::MatrixXd& z,
                                      const std::vector<double>& r,
                                      const std::vector<std::string>& z_names,
                                      const DiagnosticsConfig& config, const std::string& who,
                                      std::vector<std::string>& warnings) {
  ModelSetDiagnostics d;
  const std::size_t n = w.size();
  if (n < 2) return d;
  d.computed = true;
  double ss = 0.0;
  for (double v : w) ss += v * v;
  d.residual_rms = std::sqrt(ss / static_cast<double>(n));
  // The model-set alarm's level, split over its three tests (header).
  const double alpha = config.level;
  const double each = alpha / 3.0;

  // Level: the whitened residual is -eps in the model set, whatever the stated noise model.
  if (config.expected_noise_rms > 0.0) {
    d.expected_rms = config.expected_noise_rms;
    const double ratio = d.residual_rms / d.expected_rms;
    if (!(ratio <= config.rms_ratio_limit && ratio >= 1.0 / config.rms_ratio_limit))
      warnings.push_back(fmt::format(
          "{}: model set: residual RMS {:.3g} m is {:.3g} x the expected noise level {:.3g} m "
          "(limit {:.3g} x; sampling error {:.2g} relative): the [noise] lambda or the model set "
          "is wrong; measure the standstill noise and compare",
          who, d.residual_rms, ratio, d.expected_rms, config.rms_ratio_limit,
          1.0 / std::sqrt(2.0 * static_cast<double>(n))));
  }
  const double sigma = d.residual_rms;
  if (!(sigma > 0.0)) return d;

  // Whiteness: Ljung-Box, m degrees of freedom (the colour is known, not fitted).
  const int m = std::min<int>(config.whiteness_lags, static_cast<int>(n) - 1);
  const std::vector<double> g = autocovariance(w.data(), n, m);
  const double N = static_cast<double>(n);
  double q = 0.0;
  for (int k = 1; k <= m; ++k) {
    const double rho = g[static_cast<std::size_t>(k)] / g[0];
    q += rho * rho / (N - k);
  }
  d.whiteness_q = N * (N + 2.0) * q;
  d.whiteness_dof = std::max(1, m);
  d.whiteness_p = boost::math::cdf(
      boost::math::complement(boost::math::chi_squared(d.whiteness_dof), d.whiteness_q));
  if (d.whiteness_p < each)
    warnings.push_back(fmt::format(
        "{}: model set: residual not white: Ljung-Box Q = {:.4g} at lags 1..{} ({} dof), p = "
        "{:.2g} < {:.3g} (the model-set level {:.3g} over 3 tests), after whitening by the stated "
        "noise model: the plant is outside the model set (a resonance, a delay: extend the basis) "
        "or the noise is not as stated in [noise]",
        who, d.whiteness_q, m, d.whiteness_dof, d.whiteness_p, each, alpha));

  // Cross-correlation with the instrument columns and with r.
  thread_local std::vector<double> x, products;  // scratch, reused from update to update
  const int lags = config.correlation_lags;
  const auto nz = z.cols();
  d.xcorr_bound = bonferroni_bound(each, static_cast<double>(lags + 1) * static_cast<double>(nz));
  d.xcorr_instrument.resize(nz);
  double worst = 0.0;
  Eigen::Index worst_col = 0;
  x.resize(n);
  for (Eigen::Index c = 0; c < nz; ++c) {
    for (std::size_t t = 0; t < n; ++t) x[t] = z(static_cast<Eigen::Index>(t), c);
    Eigen::Index at = 0;
    d.xcorr_instrument[c] = max_normalised_xcorr(w, sigma, x.data(), n, lags, at, products);
    if (d.xcorr_instrument[c] > worst)
      worst = d.xcorr_instrument[c], worst_col = c, d.xcorr_instrument_lag = at;
  }
  if (worst > d.xcorr_bound)
    warnings.push_back(fmt::format(
        "{}: model set: residual correlated with the instrument {}: max |s| = {:.3g} at lag {} > "
        "{:.3g} (lags 0..{}, level {:.3g} of the model set's {:.3g}): the reference drives an "
        "error the basis cannot produce: the plant is outside the model set (extend the basis)",
        who, column_label(z_names, worst_col), worst, d.xcorr_instrument_lag, d.xcorr_bound, lags,
        each, alpha));
  d.xcorr_reference_bound = bonferroni_bound(each, static_cast<double>(lags + 1));
  d.xcorr_reference =
      max_normalised_xcorr(w, sigma, r.data(), n, lags, d.xcorr_reference_lag, products);
  if (d.xcorr_reference > d.xcorr_reference_bound)
    warnings.push_back(fmt::format(
        "{}: model set: residual correlated with r: max |s| = {:.3g} at lag {} > {:.3g} (lags "
        "0..{}, level {:.3g} of the model set's {:.3g}): the reference drives an error the basis "
        "cannot produce: the plant is outside the model set (extend the basis)",
        who, d.xcorr_reference, d.xcorr_reference_lag, d.xcorr_reference_bound, lags, each, alpha));
  return d;
}

Disagreement instruments_disagree(const Eigen::VectorXd& theta_a, const Eigen::VectorXd& std_a,
                                  const Eigen::VectorXd& theta_b, const Eigen::VectorXd& std_b,
                                  double alpha) {
  Disagreement d;
  const Eigen::Index n = theta_a.size();
  if (n == 0 || theta_b.size() != n || std_a.size() != n || std_b.size() != n) return d;
  d.bound = bonferroni_bound(alpha, static_cast<double>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = std::sqrt(std_a[i] * std_a[i] + std_b[i] * std_b[i]);
    const double v = s > 0.0 ? std::abs(theta_a[i] - theta_b[i]) / s : 0.0;
    if (v > d.statistic) d.statistic = v, d.parameter = i;
  }
  d.disagree = d.statistic > d.bound;
  return d;
}

}  // namespace ffrig
