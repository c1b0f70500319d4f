#include "ffrig/error_stats_fast.hpp"

#include <algorithm>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace ffrig {

ErrorStats error_stats_fast(const std::vector<double>& e) {
  // Four partial sums and maxima. SSE2 (baseline x86-64) where there is one, since GCC
  // vectorises neither the sum (no reassociation) nor the max.
  const std::size_t n = e.size();
  const double* x = e.data();
  std::size_t k = 0;
  double total = 0.0, peak = 0.0;
#if defined(__SSE2__)
  const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
  __m128d s0 = _mm_setzero_pd(), s1 = s0, p0 = s0, p1 = s0;
  for (; k + 4 <= n; k += 4) {
    const __m128d a = _mm_loadu_pd(x + k), b = _mm_loadu_pd(x + k + 2);
    s0 = _mm_add_pd(s0, _mm_mul_pd(a, a));
    s1 = _mm_add_pd(s1, _mm_mul_pd(b, b));
    p0 = _mm_max_pd(_mm_and_pd(a, magnitude), p0);
    p1 = _mm_max_pd(_mm_and_pd(b, magnitude), p1);
  }
  double sums[2], peaks[2];
  _mm_storeu_pd(sums, _mm_add_pd(s0, s1));
  _mm_storeu_pd(peaks, _mm_max_pd(p0, p1));
  total = sums[0] + sums[1];
  peak = std::max(peaks[0], peaks[1]);
#endif
  for (; k < n; ++k) {
    total += x[k] * x[k];
    peak = std::max(peak, std::abs(x[k]));
  }
  ErrorStats s;
  s.max_abs = peak;
  s.rms = n == 0 ? 0.0 : std::sqrt(total / static_cast<double>(n));
  return s;
}

}  // namespace ffrig
