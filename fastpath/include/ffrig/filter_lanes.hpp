// The delta-operator filter of core (filter.hpp, filter_signal_delta_into) on many signals at
// once, in SIMD lanes: the fast path's filter passes. Lane i gives bit for bit what core's
// scalar kernel gives for signal i alone (tests/unit/filter_lanes_test.cpp).
#pragma once

#include <cstddef>
#include <vector>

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

/// filter_signal_delta_into for several independent signals at once: out[i] = g[i] x[i], each
/// bit for bit what filter_signal_delta_into gives for it alone. Jobs of the same order and
/// length run side by side in delta_filter_lanes. out[i] may not alias any x[j]. Not real-time
/// safe (scratch grows on first use, per thread).
void filter_signals_delta(const TransferFunction* const* g, const std::vector<double>* const* x,
                          std::vector<double>* const* out, std::size_t count);

}  // namespace ffrig
