// Basis functions psi_i(q^-1) and the feedforward controller Cff(theta) = sum_i psi_i theta_i,
// or, with denominator functions phi_j, the rational Cff(theta) = B(theta) / A(theta) with
// B = sum_i psi_i theta_b,i, A = 1 + sum_j phi_j theta_a,j and theta = [theta_b; theta_a].
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/polynomial.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// One basis function: a FIR polynomial in q^-1 and the name its parameter goes by
/// (theta_<name> in outputs). Units: psi maps position [m] to the derivative it stands for.
struct BasisFunction {
  std::string name;
  Polynomial psi;
};

/// (1 - q^-1)^order / Ts^order: the backward-difference estimate of the order-th derivative.
BasisFunction difference_basis(const std::string& name, int order, double Ts);
inline BasisFunction velocity_basis(double Ts) { return difference_basis("v", 1, Ts); }
inline BasisFunction acceleration_basis(double Ts) { return difference_basis("a", 2, Ts); }
inline BasisFunction jerk_basis(double Ts) { return difference_basis("j", 3, Ts); }
inline BasisFunction snap_basis(double Ts) { return difference_basis("s", 4, Ts); }

/// A denominator function phi_j for a `difference = order` entry: the backward difference
/// delta^order = (1 - q^-1)^order / Ts^order without its constant term Ts^-order, i.e.
/// ((1 - q^-1)^order - 1) / Ts^order, strictly causal, so A(theta)[0] = 1 for every theta and
/// u = (B / A) r runs as the explicit recursion u(k) = (B r)(k) - sum_{i >= 1} A_i u(k - i).
/// Why this form: a denominator 1 + sum_n a_n delta^n (a continuous 1 + sum a_n s^n discretised
/// with s = delta, stable for every stable s-polynomial) has constant term c = 1 + sum a_n Ts^-n,
/// and B / (1 + sum a_n delta^n) = (B / c) / (1 + sum (a_n / c) phi_n) exactly: every such stage
/// is in the model set with theta_a,n = a_n / c, theta_b = b / c. The other strictly causal
/// choice, q^-1 delta^n, is a forward-Euler map and puts a lightly damped anti-resonance outside
/// the unit circle. @throws ConfigError for order < 1 (order 0 has nothing left).
BasisFunction denominator_difference(const std::string& name, int order, double Ts);

/// An ordered list of basis functions; theta_i multiplies the i-th function (numerator first).
class Basis {
 public:
  Basis() = default;
  /// The polynomial basis Cff = sum_i psi_i theta_i.
  /// @throws ConfigError for an empty list, an empty polynomial or a repeated name.
  explicit Basis(std::vector<BasisFunction> functions);
  /// The rational basis Cff = B / A; an empty `denominator` is the polynomial basis.
  /// @throws ConfigError as above, and for a denominator function with a non-zero constant term
  ///         or no non-zero coefficient (A must stay monic and depend on theta_a).
  Basis(std::vector<BasisFunction> numerator, std::vector<BasisFunction> denominator);

  /// n_theta: numerator and denominator parameters.
  std::size_t size() const { return functions_.size() + denominator_.size(); }
  std::size_t numerator_size() const { return functions_.size(); }
  std::size_t denominator_size() const { return denominator_.size(); }
  bool rational() const { return !denominator_.empty(); }
  /// The numerator functions psi_i (all functions of a polynomial basis).
  const std::vector<BasisFunction>& functions() const { return functions_; }
  /// The denominator functions phi_j (empty for a polynomial basis).
  const std::vector<BasisFunction>& denominator() const { return denominator_; }
  /// Parameter i's function: psi_i for i < numerator_size(), else phi_{i - numerator_size()}.
  const BasisFunction& operator[](std::size_t i) const {
    return i < functions_.size() ? functions_[i] : denominator_[i - functions_.size()];
  }
  /// Every parameter's name, numerator first.
  std::vector<std::string> names() const;
  /// Length of the longest function, numerator or denominator (the rig's message layout).
  std::size_t max_length() const;
  /// Length of the longest psi (the FIR length of B).
  std::size_t numerator_length() const;
  /// Length of A(theta): 1 + the longest phi's degree (1 for a polynomial basis).
  std::size_t denominator_length() const;

  /// Cff(theta) = sum_i psi_i theta_i as one polynomial, padded to max_length().
  /// @throws ConfigError if theta has the wrong size or the basis is rational (use cff()).
  Polynomial feedforward(const Eigen::VectorXd& theta) const;
  /// The same coefficients into `out` (resized to max_length(); no allocation once it has
  /// that size), for use at task boundaries of the control loop. Polynomial basis only.
  void feedforward_into(const Eigen::VectorXd& theta, std::vector<double>& out) const;

  /// B(theta) padded to numerator_length() and A(theta) padded to denominator_length() (A[0] = 1)
  /// into `b` and `a`, without allocating once they have those sizes. Any basis.
  /// @throws ConfigError if theta has the wrong size.
  void rational_into(const Eigen::VectorXd& theta, std::vector<double>& b,
                     std::vector<double>& a) const;
  /// B(theta) and A(theta) as polynomials.
  Polynomial numerator_polynomial(const Eigen::VectorXd& theta) const;
  Polynomial denominator_polynomial(const Eigen::VectorXd& theta) const;
  /// Cff(theta) = B(theta) / A(theta) as a transfer function (A = 1 for a polynomial basis).
  TransferFunction cff(const Eigen::VectorXd& theta) const;
  /// theta_b (the first numerator_size() entries) and theta_a (the rest).
  Eigen::VectorXd numerator_theta(const Eigen::VectorXd& theta) const;
  Eigen::VectorXd denominator_theta(const Eigen::VectorXd& theta) const;
  /// The numerator functions alone, as a polynomial basis (psi_i of the regressors).
  Basis numerator_basis() const { return Basis(functions_); }

 private:
  void check_size(const Eigen::VectorXd& theta) const;

  std::vector<BasisFunction> functions_;
  std::vector<BasisFunction> denominator_;
};

}  // namespace ffrig
