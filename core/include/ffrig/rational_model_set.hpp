// The model-set tests of a rational update Cff = B/A (rational_estimator.hpp): the residual
// whitened by its known colour, built with the rational filters, then the tests of
// residual_diagnostics.hpp on it (the same tests, levels and warnings as a polynomial basis).
//
// The residual. With u = Cfb e + F^j r (the plant input the loop applied, F^j = B^j / A^j) and
// F1 = B1 / A1 = Cff(theta^{j+1}), the polynomial derivation (residual_whitening.hpp) whitens
// u - F1 y by Q = (Cfb + F1)^-1 (S H = 1) or 1 / (H F1) (white or coloured v). Multiplied out
// by A1 so that no 1 / A1 is run on y:
//   w = Q_A (A1 u - B1 y),   Q_A = Q / A1 = Dc / (Nc A1 + Dc B1)   (S H = 1)
//                                        = 1 / (H B1)             (white or coloured v).
// In the model set (P = A0 / B0, theta^{j+1} = theta0) with S H = 1, the plant input is
// u = P^-1 (y - eps) - Cfb eps, so A0 u - B0 y = -(Nc A0 + Dc B0) / Dc eps and w = -eps: white,
// at the level lambda. A1 u - B1 y is affine in theta^{j+1} (columns -psi_i y and +phi_k u), so
// the estimate's own error is taken out by least squares along
//   B = Q_A [psi_i y_hat, phi_k u_hat],   y_hat = r - g1 (F1 - F^j) r,   u_hat = F1 y_hat,
// the model's reference-driven output and input (y_hat rather than y for the reason given in
// residual_whitening.hpp: y's noise part would take a part of eps out with the projection).
// Exactly, with y' = y - eps and u' = u + Cfb eps the plant's noise-free output and input
// (A0 u' = B0 y'), w = -eps + Q_A [phi_k u', -psi_i y'] (theta^{j+1} - theta0). The first pass
// leaves Q_A [phi_k (u' - u_hat), psi_i (y' - y_hat)] times the estimate's error: the noise-driven
// part of the loop, coloured near the anti-resonance, which m1's spread in A makes visible to
// the whiteness test. So a second pass projects along the columns from y' and u' estimated with
// eps ~ -w of the first (white or coloured v: y' = y - H eps, u' = u).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/robust_covariance.hpp"

namespace ffrig {

/// Q_A above for the stated noise model at theta^{j+1}.
/// @throws UnstableLoopFilterError if (Cfb + F1)^-1 is unstable (S H = 1); UnstableFilterError
/// if 1 / B1 has a pole outside the unit circle beyond the differences at z = 1 (white /
/// coloured v).
TransferFunction rational_whitening_filter(const LoopModel& model, NoiseModel noise_model,
                                           const TransferFunction& noise_filter,
                                           const Eigen::VectorXd& theta_next);

/// w less its least-squares part along B (above), from the task's r, y, e and theta^Delta.
/// @throws as rational_whitening_filter.
std::vector<double> rational_whitened_residual(const LoopModel& model, NoiseModel noise_model,
                                               const TransferFunction& noise_filter,
                                               const TaskData& task, const Eigen::VectorXd& delta);

/// Fills u.diagnostics and appends the tests' warnings to u.warnings (nothing when
/// config.diagnostics is off), and returns the residual's AR noise colour for the covariance
/// (robust_covariance.hpp; order 0 with config.noise_max_order = 0), fitted on the residual
/// whitened by S H = 1 as model_set_analysis.hpp fits a polynomial basis' (u.noise_order). z is
/// the instrument of the last solve. A theta^{j+1} whose whitening filter is unstable skips the
/// tests with a warning naming the pole (order 0).
NoiseColour analyse_rational_model_set(const LoopModel& model, const EstimatorConfig& config,
                                       const Instrument& instrument, const TaskData& task,
                                       const Eigen::VectorXd& delta, const Eigen::MatrixXd& z,
                                       Update& u);

}  // namespace ffrig
