// What the SIMD filter lanes (filter_lanes.cpp, residual_lanes.cpp) share: the idle lanes'
// input, zeros that are never written (grown once per thread instead of filled for every group
// of lanes), and the interleaved coefficients of a group.
#pragma once

#include <cstddef>
#include <vector>

namespace ffrig {

/// n zeros, valid on this thread until a call with a larger n.
inline const double* zero_signal(std::size_t n) {
  thread_local std::vector<double> z;
  if (z.size() < n) z.resize(n, 0.0);
  return z.data();
}

/// Coefficient i of lane j at i * width + j (b and a, order + 1 each); lanes past `count` get
/// a zero filter. Lane: anything with b and a pointers.
template <typename Lane>
__attribute__((always_inline)) inline void interleave_filters(int order, std::size_t width,
                                                              const Lane* lanes, std::size_t count,
                                                              double* b, double* a) {
  for (std::size_t j = 0; j < width; ++j)
    for (int i = 0; i <= order; ++i) {
      b[static_cast<std::size_t>(i) * width + j] = j < count ? lanes[j].b[i] : 0.0;
      a[static_cast<std::size_t>(i) * width + j] = j < count ? lanes[j].a[i] : 0.0;
    }
}

}  // namespace ffrig
