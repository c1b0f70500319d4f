// The AR noise colour of the model set's output error and the recoloured sandwich
// (robust_covariance.hpp).
#include "ffrig/robust_covariance.hpp"

#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/lagged_products.hpp"

namespace ffrig {

std::vector<double> autocovariance(const double* x, std::size_t n, int max_lag) {
  std::vector<double> g(static_cast<std::size_t>(max_lag) + 1, 0.0);
  if (n == 0) return g;
  lagged_products(x, x, n, max_lag, g.data());
  for (double& v : g) v /= static_cast<double>(n);
  return g;
}

NoiseColour fit_noise_colour(const double* x, std::size_t n, int max_order, int window) {
  if (max_order < 0) throw ConfigError("fit_noise_colour: max_order must be >= 0");
  if (n > 0 && static_cast<std::size_t>(max_order) >= n) max_order = static_cast<int>(n) - 1;
  NoiseColour best;
  const std::vector<double> g = autocovariance(x, n, max_order);
  best.residual_variance = g[0];
  best.innovation_variance = g[0];
  if (!(g[0] > 0.0) || !std::isfinite(g[0]) || max_order == 0) return best;
  const double N = static_cast<double>(n);
  double best_bic = N * std::log(g[0]);
  // Levinson-Durbin: a holds A of order k, sigma2 its prediction error variance.
  std::vector<double> a{1.0}, next;
  double sigma2 = g[0];
  for (int k = 1; k <= max_order; ++k) {
    double acc = g[static_cast<std::size_t>(k)];
    for (int i = 1; i < k; ++i)
      acc += a[static_cast<std::size_t>(i)] * g[static_cast<std::size_t>(k - i)];
    const double kappa = -acc / sigma2;
    if (!(std::abs(kappa) < 1.0)) break;  // numerically singular: stop at the last good order
    next.assign(static_cast<std::size_t>(k) + 1, 0.0);
    next[0] = 1.0;
    for (int i = 1; i < k; ++i)
      next[static_cast<std::size_t>(i)] =
          a[static_cast<std::size_t>(i)] + kappa * a[static_cast<std::size_t>(k - i)];
    next[static_cast<std::size_t>(k)] = kappa;
    a.swap(next);
    sigma2 *= 1.0 - kappa * kappa;
    if (!(sigma2 > 0.0)) break;
    const double bic = N * std::log(sigma2) + k * std::log(N);
    if (bic < best_bic) {
      best_bic = bic;
      best.a = a;
      best.innovation_variance = sigma2;
    }
  }
  if (best.order() > 0 && window > 0) best.autocovariance = autocovariance(x, n, window);
  return best;
}

void apply_ar(const NoiseColour& c, std::vector<double>& x) {
  const std::size_t p = c.a.size() - 1;
  if (p == 0) return;
  for (std::size_t t = x.size(); t-- > 0;) {
    double s = x[t];
    for (std::size_t k = 1; k <= p && k <= t; ++k) s += c.a[k] * x[t - k];
    x[t] = s;
  }
}

void apply_inverse_ar(const NoiseColour& c, double* x, std::size_t n) {
  const std::size_t p = c.a.size() - 1;
  if (p == 0) return;
  for (std::size_t t = 0; t < n; ++t) {
    double s = x[t];
    for (std::size_t k = 1; k <= p && k <= t; ++k) s -= c.a[k] * x[t - k];
    x[t] = s;
  }
}

double parzen_window(double u) {
  u = std::abs(u);
  if (u <= 0.5) return 1.0 - 6.0 * u * u + 6.0 * u * u * u;
  if (u <= 1.0) return 2.0 * (1.0 - u) * (1.0 - u) * (1.0 - u);
  return 0.0;
}

Eigen::MatrixXd coloured_sandwich(const NoiseColour& c, const Eigen::MatrixXd& gain,
                                  const Eigen::MatrixXd& reversed_filtered) {
  const Eigen::Index n = reversed_filtered.rows(), nz = reversed_filtered.cols();
  if (gain.cols() != nz || c.autocovariance.empty())
    throw LengthMismatchError("coloured_sandwich: gain, instrument or autocovariance do not match");
  const auto width = static_cast<Eigen::Index>(c.autocovariance.size());
  // S = sum_{|l| < width} k(l / width) gamma(l) sum_s w(s) w(s + l)^T; a lag and its negative
  // give a matrix and its transpose (reversed time swaps them, which the sum does not see).
  Eigen::MatrixXd S = c.autocovariance[0] * (reversed_filtered.transpose() * reversed_filtered);
  for (Eigen::Index l = 1; l < width && l < n; ++l) {
    const double weight = parzen_window(static_cast<double>(l) / static_cast<double>(width)) *
                          c.autocovariance[static_cast<std::size_t>(l)];
    if (weight == 0.0) continue;
    const Eigen::MatrixXd wl =
        reversed_filtered.topRows(n - l).transpose() * reversed_filtered.bottomRows(n - l);
    S += weight * (wl + wl.transpose());
  }
  return gain * S * gain.transpose();
}

}  // namespace ffrig
