// The FIR of core's basis_applied_into (instruments.hpp) in 4-wide vectors: the fast path's
// Psi x. The same sums in the same order, lane by lane, so the same bits as core's scalar loop
// (tests/unit/fir_kernel_test.cpp).
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "ffrig/basis.hpp"

namespace ffrig {

/// basis_applied_into(basis, x, n, out), bit for bit: column i = psi_i applied to x[0..n) from
/// rest. `out` is resized to n x basis.size().
void basis_applied_fast_into(const Basis& basis, const double* x, std::size_t n,
                             Eigen::MatrixXd& out);

/// out[k] = a[k] + (Psi x)[k] w, bit for bit what Eigen gives for `a + P * w` with P =
/// basis_applied_fast_into(x) (its matrix-vector kernel: the terms P(k, i) w_i summed from 0 in
/// column order, then added to a[k]), without forming P: the covariance's h x = x + Psi delta g x
/// (batched_estimator.cpp). `out` holds n values and may not overlap x or a.
void basis_combination_fast_into(const Basis& basis, const double* x, std::size_t n,
                                 const double* a, const double* w, double* out);

}  // namespace ffrig
