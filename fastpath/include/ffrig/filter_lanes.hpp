// The delta-operator filter of core (filter.hpp, filter_signal_delta_into) on many signals at
// once, in SIMD lanes: the fast path's filter passes. Lane i gives bit for bit what core's
// scalar kernel gives for signal i alone (tests/unit/filter_lanes_test.cpp).
#pragma once

#include <cstddef>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// One signal of delta_filter_lanes: its coefficients (order + 1 each, as delta_coefficients
/// gives them), input and output.
struct DeltaLane {
  const double* b = nullptr;
  const double* a = nullptr;
  const double* x = nullptr;
  double* y = nullptr;
};
/// delta_filter on `count` signals of the same order and length, in SIMD lanes (AVX-512, AVX2
/// or SSE2, chosen at run time); lane i gives delta_filter's bits for lane i alone, whatever the
/// other lanes and the CPU. @throws ConfigError unless 1 <= order <= max_delta_kernel_order().
void delta_filter_lanes(int order, std::size_t len, const DeltaLane* lanes, std::size_t count);

/// One signal of residual_filter_lanes: out = plus + Psi (g x) w, g given by its delta
/// coefficients as in DeltaLane (filter.y is not used).
struct ResidualLane {
  DeltaLane filter;
  const double* plus = nullptr;     // len samples
  const double* weights = nullptr;  // one per basis function
  double* out = nullptr;            // len samples
};
/// The covariance's residual filter h x = L x + Psi delta (g L x) on `count` signals of the same
/// order and length: bit for bit delta_filter_lanes (y = g x) followed by
/// basis_combination_fast_into(basis, y, len, plus, weights, out) for each, without the
/// len-sample y: the lanes run in pieces of a few hundred samples that stay in the L1 cache.
/// @throws ConfigError unless 1 <= order <= max_delta_kernel_order().
void residual_filter_lanes(int order, const Basis& basis, std::size_t len,
                           const ResidualLane* lanes, std::size_t count);

/// filter_signal_delta_into for several independent signals at once: out[i] = g[i] x[i], each
/// bit for bit what filter_signal_delta_into gives for it alone. Jobs of the same order and
/// length run side by side in delta_filter_lanes. out[i] may not alias any x[j]. Not real-time
/// safe (scratch grows on first use, per thread).
void filter_signals_delta(const TransferFunction* const* g, const std::vector<double>* const* x,
                          std::vector<double>* const* out, std::size_t count);

}  // namespace ffrig
