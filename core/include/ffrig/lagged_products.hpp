// Lagged products sum_t a(t) b(t - l) for every lag l = 0 .. max_lag at once: the kernel of the
// per-update autocovariances and cross-correlations (robust_covariance.hpp,
// residual_diagnostics.hpp), which ran one lag at a time and were most of an update's cost.
//
// Every lag's sum runs over t = l .. n-1 in increasing t, exactly as the plain one-lag-at-a-time
// loop (lagged_products_reference) adds it, so both give the same bits: the fast kernel only
// interchanges the loops (t outside, the lags inside, where they vectorise over contiguous
// partial sums), never the order of the additions into any one sum.
#pragma once

#include <cstddef>

namespace ffrig {

/// out[l] = sum_{t = l}^{n-1} a[t] b[t - l] for l = 0 .. max_lag (0 for l >= n), each sum in
/// increasing t. Allocation-free after the first call of a thread with this n (one scratch
/// buffer of n doubles, the time-reversed b).
void lagged_products(const double* a, const double* b, std::size_t n, int max_lag, double* out);

/// The same sums lag by lag, the plain loop: the reference lagged_products is tested against.
void lagged_products_reference(const double* a, const double* b, std::size_t n, int max_lag,
                               double* out);

}  // namespace ffrig
