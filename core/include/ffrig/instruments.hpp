// The signals the estimators are built from: the regressor phi^j = Psi (Cfb + Cff^j)^-1 y_m
// (eq. 4) and the instruments of Table I. Each is a matrix of N rows and one column per basis
// function, column i = psi_i applied to one common filtered signal.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// What the estimators know of the loop: the feedback controller and the basis. Only the
/// benchmark instrument `opt` also needs the true plant, which no real lab has.
struct LoopModel {
  TransferFunction feedback;  ///< Cfb
  Basis basis;
  std::optional<TransferFunction> true_plant;  ///< P, for `opt` and the theory of Table I
};

/// (Cfb + Cff(theta))^-1 = Dc / (Nc + Dc F_theta) as one rational filter (for a rational basis
/// Dc A / (Nc A + Dc B)). Its poles lie next to
/// z = 1, so it is never formed as an inverse followed by separate steps (docs/paper-setup.md).
/// @throws UnstableFilterError if it is unstable, naming theta.
TransferFunction inverse_loop_filter(const LoopModel& model, const Eigen::VectorXd& theta);

/// S P = P / (1 + P Cfb) from the true plant. @throws ConfigError without a true plant.
TransferFunction process_sensitivity(const LoopModel& model);

/// Column i = psi_i (g x), i.e. Psi g x with g applied once.
Eigen::MatrixXd basis_filtered(const Basis& basis, const TransferFunction& g,
                               const std::vector<double>& x);

/// Column i = psi_i x (the instrument of Method 1 when x = r); the numerator functions only.
Eigen::MatrixXd basis_applied(const Basis& basis, const std::vector<double>& x);
/// The same from x[0..n) into `out` (resized to n x basis.numerator_size(); no allocation if it has
/// that size already).
void basis_applied_into(const Basis& basis, const double* x, std::size_t n, Eigen::MatrixXd& out);

/// Appends `lags` delayed copies of every column (zero before the start): n_z = n (1 + lags),
/// the extended instruments of the general criterion.
Eigen::MatrixXd with_lags(const Eigen::MatrixXd& z, int lags);

}  // namespace ffrig
