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

}  // namespace ffrig
