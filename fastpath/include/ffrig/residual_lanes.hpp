// The covariance's residual filter h x = x + (Psi g x) delta (batched_estimator.cpp) in one pass
// a signal: the delta-operator filter g (filter_lanes.hpp) and the basis's FIRs on its output in
// SIMD lanes, the FIRs fed from the filter's last outputs in registers, the input read backwards
// straight from the instrument's column. Bit for bit what filter_signals_delta on the reversed
// copy followed by basis_combination_fast_into gives (tests/unit/residual_lanes_test.cpp),
// without the copy, the N-sample g x and the pass that reads both back.
#pragma once

#include <cstddef>

#include "ffrig/basis.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// One signal of residual_filters_reversed. The pointers must stay valid during the call.
struct ResidualJob {
  const TransferFunction* g = nullptr;
  const double* x = nullptr;  // n samples, taken in reverse: sample k is x[n - 1 - k]
  std::size_t n = 0;
  const double* w = nullptr;  // basis.size() weights (delta)
  double* y = nullptr;        // n samples of h x; may not overlap x
};

/// For every job: v = x reversed in time, y = v + (Psi (g v)) w, bit for bit what
/// filter_signals_delta(g, v) then basis_combination_fast_into(basis, g v, n, v, w, y) give.
/// Jobs of the same filter order and length share SIMD lanes; a basis or filter the lanes do
/// not take (more than 4 functions or 5 taps, an order outside 1..max_delta_kernel_order(),
/// fewer than 2 samples) runs those two steps themselves. Not real-time safe (per-thread scratch).
void residual_filters_reversed(const Basis& basis, const ResidualJob* jobs, std::size_t count);

}  // namespace ffrig
