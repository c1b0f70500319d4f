// core's error_stats (error_stats.hpp) in SSE2: a study computes it for every task. The maximum
// is the same bits; the sum of squares runs in four interleaved partial sums instead of one, so
// the RMS agrees with the reference to within (n + 4) u of itself (u = 2^-53; the rounding bound
// of an n-term sum of non-negative terms in any order, plus the division and the root), which
// tests/unit/error_stats_fast_test.cpp checks.
#pragma once

#include <vector>

#include "ffrig/error_stats.hpp"

namespace ffrig {

/// error_stats(e) with four partial sums and maxima (SSE2 where the target has it).
ErrorStats error_stats_fast(const std::vector<double>& e);

}  // namespace ffrig
