// The servo error's figures of merit (error_stats.hpp): hand-derived values, a sine's RMS and
// the exact scaling by a power of two.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ffrig/error_stats.hpp"

namespace ffrig {
namespace {

TEST(ErrorStats, HandDerivedValues) {
  const ErrorStats s = error_stats({3.0, -4.0});
  EXPECT_EQ(s.rms, std::sqrt(12.5));  // (9 + 16) / 2
  EXPECT_EQ(s.max_abs, 4.0);          // the magnitude, whatever the sign
  const ErrorStats c = error_stats(std::vector<double>(7, -0.25));
  EXPECT_EQ(c.rms, 0.25);  // a constant's RMS is its magnitude (every partial sum exact)
  EXPECT_EQ(c.max_abs, 0.25);
  EXPECT_EQ(error_stats({}).rms, 0.0);  // no samples: no error, not NaN
  EXPECT_EQ(error_stats({}).max_abs, 0.0);
}

TEST(ErrorStats, ASineOverWholePeriodsHasRmsAmplitudeOverRootTwo) {
  // sum_k sin^2(2 pi k / P) = P / 2 for P > 2, so over m whole periods the RMS is A / sqrt(2)
  // (to the rounding of n terms, n u relative) and the peak is A at k = P / 4.
  const double amplitude = 3.5;
  const int period = 40, periods = 25, n = period * periods;
  std::vector<double> e(n);
  for (int k = 0; k < n; ++k) e[k] = amplitude * std::sin(2.0 * M_PI * k / period);
  const ErrorStats s = error_stats(e);
  EXPECT_NEAR(s.rms, amplitude / std::sqrt(2.0), n * 0x1.0p-52 * amplitude);
  EXPECT_NEAR(s.max_abs, amplitude, 4.0 * 0x1.0p-52 * amplitude);
}

TEST(ErrorStats, ScalingByAPowerOfTwoScalesBothExactly) {
  const std::vector<double> e = {0.1, -2.7, 1e-3, 5.5, -0.3};
  std::vector<double> scaled;
  for (const double x : e) scaled.push_back(-8.0 * x);
  const ErrorStats a = error_stats(e), b = error_stats(scaled);
  EXPECT_EQ(b.rms, 8.0 * a.rms);  // a power of two changes exponents only
  EXPECT_EQ(b.max_abs, 8.0 * a.max_abs);
  EXPECT_EQ(a.max_abs, 5.5);
}

}  // namespace
}  // namespace ffrig
