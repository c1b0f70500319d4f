// Lagged products of two signals for all lags in one pass (lagged_products.hpp).
#include "ffrig/lagged_products.hpp"

#include <algorithm>
#include <vector>

namespace ffrig {

void lagged_products_reference(const double* a, const double* b, std::size_t n, int max_lag,
                               double* out) {
  for (int l = 0; l <= max_lag; ++l) {
    const auto lag = static_cast<std::size_t>(l);
    double s = 0.0;
    for (std::size_t t = lag; t < n; ++t) s += a[t] * b[t - lag];
    out[lag] = s;
  }
}

void lagged_products(const double* a, const double* b, std::size_t n, int max_lag, double* out) {
  if (max_lag < 0) return;
  const auto lags = static_cast<std::size_t>(max_lag) + 1;
  std::fill(out, out + lags, 0.0);
  // br[k] = b[n - 1 - k]: b(t - l) for l = 0, 1, ... is br[n - 1 - t + l], contiguous in l.
  thread_local std::vector<double> reversed;
  reversed.resize(n);
  double* __restrict br = reversed.data();
  for (std::size_t k = 0; k < n; ++k) br[k] = b[n - 1 - k];
  double* __restrict s = out;
  // s[l] gets its term of time t after those of every earlier t: each sum's own order.
  const auto one_time = [&](std::size_t t) {
    const double at = a[t];
    const double* __restrict col = br + (n - 1 - t);
    const std::size_t m = std::min(lags, t + 1);  // lags l <= t only
    for (std::size_t l = 0; l < m; ++l) s[l] += at * col[l];
  };
  const std::size_t head = std::min(lags - 1, n);  // before it, not every lag has a term
  std::size_t t = 0;
  for (; t < head; ++t) one_time(t);
  // Then four times at once: each s[l] is loaded once and gets the terms of t, t+1, t+2, t+3 in
  // that order, its own order still.
  for (; t + 4 <= n; t += 4) {
    const double a0 = a[t], a1 = a[t + 1], a2 = a[t + 2], a3 = a[t + 3];
    const double* __restrict c0 = br + (n - 1 - t);
    const double* __restrict c1 = c0 - 1;
    const double* __restrict c2 = c0 - 2;
    const double* __restrict c3 = c0 - 3;
    for (std::size_t l = 0; l < lags; ++l) {
      double v = s[l];
      v += a0 * c0[l];
      v += a1 * c1[l];
      v += a2 * c2[l];
      v += a3 * c3[l];
      s[l] = v;
    }
  }
  for (; t < n; ++t) one_time(t);
}

}  // namespace ffrig
