// The SSE2 error statistics (error_stats_fast.hpp): hand-derived values, and core's plain sum
// (error_stats.hpp) to the rounding bound of a reordered sum.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "ffrig/error_stats.hpp"
#include "ffrig/error_stats_fast.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

TEST(ErrorStatsFast, HandDerivedValues) {
  const ErrorStats f = error_stats_fast({3.0, -4.0, 0.0, 0.0, 1.0});
  EXPECT_EQ(f.rms, std::sqrt(26.0 / 5.0));  // every partial sum here is exact
  EXPECT_EQ(f.max_abs, 4.0);
  EXPECT_EQ(error_stats_fast({}).rms, 0.0);
  EXPECT_EQ(error_stats_fast({}).max_abs, 0.0);
}

TEST(ErrorStatsFast, AgreesWithThePlainSumToTheRoundingBound) {
  // The maximum is order-free: the same bits. The sums of squares differ in order only; each of
  // n non-negative terms summed in any order is within gamma_{n-1} ~ (n - 1) u of the exact sum
  // (u = 2^-53), and the division and the square root add u each, so the two RMS values differ
  // by at most (n + 4) u of the RMS.
  constexpr double kU = 0x1.0p-53;
  for (std::size_t n : {1u, 3u, 4u, 5u, 7u, 64u, 1001u, 100003u}) {
    std::vector<double> e = test::noise(n, 77 + n);
    for (std::size_t k = 0; k < n; k += 5) e[k] *= 1e3;  // a spread of magnitudes
    const ErrorStats ref = error_stats(e), fast = error_stats_fast(e);
    EXPECT_EQ(std::memcmp(&ref.max_abs, &fast.max_abs, sizeof(double)), 0) << n;
    EXPECT_LE(std::abs(fast.rms - ref.rms), (static_cast<double>(n) + 4.0) * kU * ref.rms) << n;
  }
}

}  // namespace
}  // namespace ffrig
