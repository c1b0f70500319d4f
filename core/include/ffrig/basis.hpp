// Basis functions psi_i(q^-1) and the feedforward controller Cff(theta) = sum_i psi_i theta_i.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/polynomial.hpp"

namespace ffrig {

/// One basis function: a FIR polynomial in q^-1, the name its parameter goes by
/// (theta_<name> in outputs) and theta's unit. Units: psi maps position [m] to the derivative
/// it stands for.
struct BasisFunction {
  std::string name;
  Polynomial psi;
  /// theta's unit, for figures and outputs only (the math ignores it): the config's
  /// `unit = "..."`, else (empty here) filled in by Basis from psi (derived_unit).
  std::string unit = {};
};

/// theta's unit for a k-th derivative basis function: the loop's input u is a force [N], its
/// output y a position [m], so theta_k [N] / [m s^-k] = [kg s^(k-2)], with the usual names
/// N/m, N s/m and kg for k = 0, 1, 2 (README, "Units of theta").
std::string unit_of_order(int k);
/// How many times (1 - q^-1) divides the FIR polynomial sum_i c_i q^-i: the order of the
/// derivative psi estimates at low frequency.
int zeros_at_one(const std::vector<double>& coefficients, double rel_tol = 1e-9);
/// theta's unit read from psi: unit_of_order(zeros_at_one(psi)).
std::string derived_unit(const Polynomial& psi);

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
  /// A function without a unit gets derived_unit(psi).
  /// @throws ConfigError for an empty list, an empty polynomial or a repeated name.
  explicit Basis(std::vector<BasisFunction> functions);

  std::size_t size() const { return functions_.size(); }
  const std::vector<BasisFunction>& functions() const { return functions_; }
  const BasisFunction& operator[](std::size_t i) const { return functions_[i]; }
  std::vector<std::string> names() const;
  /// theta's unit per function, in order.
  std::vector<std::string> units() const;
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
