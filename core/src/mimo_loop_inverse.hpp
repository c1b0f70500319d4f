// Core-internal: y = (Cfb + Cff(theta))^-1 x for a multi-axis loop, the filter every column of
// the MIMO regressor, instrument and covariance goes through (mimo_estimator.cpp).
//
// Why not one rational filter per entry (adj(Q) D / det(Q), mimo_inverse_loop_filter): det(Q)
// has twice the SISO order with every root clustered next to z = 1, and its coefficients in
// q^-1, rounded to double, misplace those roots: measured on the H-drive of the tests, the
// residual of the noise-free relation is 8 % of e. Here M = Cfb + Cff is split into its
// diagonal, each inverted as the SISO loop filter D_a / (N_a + D_a F_aa), and the off-diagonal
// entries, and M w = x is solved sample by sample: w_a = g_a (x_a - sum_b M_ab w_b), the
// instantaneous terms of g_a and M_ab solved together. A diagonal M is the SISO filters on
// whole signals (filter_signal_delta_into, the SISO bits). In the delta operator and long
// double, adj(Q) D / det(Q) is exact enough: the regressor of rational entries is formed so
// (delta_inverse, mimo_rational_columns.hpp; noise-free 1e-11 from theta0), prop's instrument
// and the covariance of rational entries still go through here.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

#include "ffrig/mimo_stage.hpp"

namespace ffrig::internal {

class LoopInverse {
 public:
  /// M = Cfb + Cff(theta), or its transpose (for the adjoint of a filter through M^-1).
  /// @throws UnstableFilterError if M^-1 is unstable: a diagonal loop 1 / M_aa, or the coupling
  ///         by the generalised Nyquist criterion.
  LoopInverse(const MimoLoopModel& model, const Eigen::VectorXd& theta, bool transposed = false);
  /// out = M^-1 x from rest (n signals of one length); a zero input signal may be empty.
  void apply(const std::vector<std::vector<double>>& x,
             std::vector<std::vector<double>>& out) const;
  bool diagonal() const { return diagonal_; }
  std::size_t axes() const { return n_; }

 private:
  void require_stable(const MimoLoopModel& model, const Eigen::VectorXd& theta) const;
  void build_polynomial(const MimoLoopModel& model, const Eigen::VectorXd& theta, bool transposed);
  void build_rational(const MimoLoopModel& model, const Eigen::VectorXd& theta, bool transposed);
  std::size_t n_;
  std::vector<TransferFunction> g_;    // 1 / M_aa, the SISO form
  std::vector<TransferFunction> off_;  // M_ab for a != b (row-major; zero on the diagonal)
  bool diagonal_ = true;
  Eigen::PartialPivLU<Eigen::MatrixXd> instantaneous_;  // I + diag(g_a[0]) M_ab[0]
};

}  // namespace ffrig::internal
