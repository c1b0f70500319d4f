#include "ffrig/error_stats.hpp"

#include <algorithm>
#include <cmath>

namespace ffrig {

ErrorStats error_stats(const std::vector<double>& e) {
  double total = 0.0, peak = 0.0;
  for (const double x : e) {
    total += x * x;
    peak = std::max(peak, std::abs(x));
  }
  ErrorStats s;
  s.max_abs = peak;
  s.rms = e.empty() ? 0.0 : std::sqrt(total / static_cast<double>(e.size()));
  return s;
}

}  // namespace ffrig
