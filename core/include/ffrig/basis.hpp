// Basis functions psi_i(q^-1) and the feedforward controller Cff(theta) = sum_i psi_i theta_i.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/polynomial.hpp"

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

/// An ordered list of basis functions; theta_i multiplies functions()[i].
class Basis {
 public:
  Basis() = default;
  /// @throws ConfigError for an empty list, an empty polynomial or a repeated name.
  explicit Basis(std::vector<BasisFunction> functions);

  std::size_t size() const { return functions_.size(); }
  const std::vector<BasisFunction>& functions() const { return functions_; }
  const BasisFunction& operator[](std::size_t i) const { return functions_[i]; }
  std::vector<std::string> names() const;
  /// Length of the longest psi (the FIR length of Cff).
  std::size_t max_length() const;

  /// Cff(theta) = sum_i psi_i theta_i as one polynomial, padded to max_length().
  /// @throws ConfigError if theta has the wrong size.
  Polynomial feedforward(const Eigen::VectorXd& theta) const;
  /// The same coefficients into `out` (resized to max_length(); no allocation once it has
  /// that size), for use at task boundaries of the control loop.
  void feedforward_into(const Eigen::VectorXd& theta, std::vector<double>& out) const;

 private:
  std::vector<BasisFunction> functions_;
};

}  // namespace ffrig
