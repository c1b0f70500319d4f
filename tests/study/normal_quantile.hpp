// The two-sided normal quantile the statistical tests' tolerances are built from.
#pragma once

#include <cmath>

namespace ffrig::test {

/// z with P(|N(0, 1)| > z) = alpha (the upper alpha/2 quantile), by bisection on erfc: exact to
/// the last bits for any alpha a family-wise Bonferroni split makes, with no table to trust.
inline double two_sided_z(double alpha) {
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace ffrig::test
