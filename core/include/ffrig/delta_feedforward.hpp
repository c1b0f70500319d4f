// A rational Cff = B(theta) / A(theta) run as a filter in the delta operator, in long double: B
// and A summed from the basis functions' delta coefficients as the estimator's model and the exact
// plant sum them (extended_delta.hpp). The one-axis controller and each rational entry of a
// multi-axis axis controller run it, so both apply the same bits. In q^-1, with B's differences
// divided out and their remainder B(1) dropped, the loop at a theta^j near theta0 ran a Cff the
// estimator does not model, which kept a noise-free update 3e-8 from theta0.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/delta_recursion.hpp"

namespace ffrig {

class DeltaFeedforward {
 public:
  DeltaFeedforward() = default;
  /// Every function's delta coefficients at Cff's degree n, once, so that set_theta only sums.
  /// `basis` must be rational.
  explicit DeltaFeedforward(const Basis& basis);
  /// B(theta) / A(theta) from rest (A's stability is the caller's check). Allocation-free.
  void set_theta(const Eigen::VectorXd& theta);
  /// One sample of B/A r, in long double.
  long double step(long double r) { return recursion_.step(r); }
  void reset() { recursion_.reset(); }

 private:
  std::size_t numerator_size_ = 0;
  DeltaRecursion recursion_;
  std::vector<std::vector<long double>> delta_functions_;  // psi_i in delta at degree n, once
  std::vector<long double> delta_b_, delta_a_;             // B(theta), A(theta) in delta
  std::vector<long double> normalised_b_, normalised_a_;   // of delta^-j, / A's q^0 term
};

}  // namespace ffrig
