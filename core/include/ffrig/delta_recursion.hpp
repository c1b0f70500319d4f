// A filter realised in the delta operator (delta = q - 1), coefficients, state and arithmetic in
// long double, stepped one sample at a time: the rational stage's exact plant (plant.hpp) and
// the rational regressor's filters (extended_delta.hpp) run on it. Poles at or next to z = 1
// (a rigid body's integrators, a lightly damped resonance) are accumulators here, whose
// coefficients stay exact; in q^-1 they are coefficients that cancel to ~eps of ~1e8.
#pragma once

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

namespace ffrig {

class DeltaRecursion {
 public:
  DeltaRecursion() = default;
  /// b[j], a[j]: the coefficients of delta^-j, normalised so that a[0] = 1 (same length n + 1).
  /// Sized here: step() and reset() never allocate.
  DeltaRecursion(std::vector<long double> b, std::vector<long double> a)
      : b_(std::move(b)), a_(std::move(a)), state_(b_.size(), 0.0L) {}
  /// Direct form II transposed with accumulators for delays (filter.cpp's delta kernel).
  long double step(long double x) {
    const std::size_t n = b_.size() - 1;
    const long double y = b_[0] * x + state_[0];
    for (std::size_t i = 0; i < n; ++i)
      state_[i] += b_[i + 1] * x - a_[i + 1] * y + state_[i + 1];  // state_[n] stays 0
    return y;
  }
  void reset() { std::fill(state_.begin(), state_.end(), 0.0L); }
  /// New coefficients of the constructed length, from rest. Allocation-free.
  void set_coefficients(const std::vector<long double>& b, const std::vector<long double>& a) {
    std::copy(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(b_.size()), b_.begin());
    std::copy(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(a_.size()), a_.begin());
    reset();
  }

 private:
  std::vector<long double> b_{0.0L}, a_{1.0L}, state_{0.0L};
};

}  // namespace ffrig
