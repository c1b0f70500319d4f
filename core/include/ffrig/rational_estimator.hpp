// The update of a rational Cff(theta) = B(theta) / A(theta) (basis.hpp) from one task, by the
// paper's instrumental variables, reference form (plain Eigen, one task at a time).
//
// The relation. With P = A0 / B0 (theta0 in the model set), the task run at theta^j with
// F^j = B^j / A^j, g = (Cfb + F^j)^-1 and S H = 1, the servo error is
//   e = (F0 - F^j) g y - (F0 + Cfb) g eps.
// F0 - F^j = (B0 - F^j A0) / A0 with B0 - F^j A0 = Psi db - F^j Phi da linear in
// dtheta = theta0 - theta^j. Multiplied by A0 = A^j + Phi da and filtered by 1 / A^j
// (Steiglitz-McBride's filter, at the task's own A^j):
//   e = sum_i (psi_i g y / A^j) db_i - sum_k (phi_k w / A^j) da_k + rho,   w = e + F^j g y,
//   rho = -(A0 / A^j) (F0 + Cfb) g eps = -(Nc A0 + Dc B0) / (Nc A^j + Dc B^j) eps.
// This is exact (no term of second order is dropped: the A0 e that the 1/A0 leaves is moved into
// the regressor through w) and linear in dtheta, so one solve of (4) per task suffices and
// noise-free any instrument recovers theta0 in one update. Without noise w = F0 g y, and the
// regressor is the Gauss-Newton linearisation of the rational error at theta0,
// [psi_i S P r / A, -phi_k B S P r / A^2] = -d e / d theta (Boeren, Blanken, Bruijnen, Oomen 2018;
// Blanken et al. 2017), to which it tends as theta^j -> theta0.
//
// The instruments carried over (each is the regressor's columns with the noisy y, w replaced):
//   ls   z = phi (biased under noise, as in the paper)
//   m1   psi_i r / A^j,  -phi_k F^j r / A^j  (the loop dropped, F^j = B^j / A^j kept; Psi r of
//        both parts where that is better conditioned, as at A^j = 1: rational_estimator.cpp)
//   m2   the regressor of the second task run with the same theta
//   prop psi_i g_b r / A^j,  -phi_k F_b g_b r / A^j,  g_b, F_b at theta_b = theta^j + delta,
//        bootstrapped to its fixed point as in the polynomial case (Sect. V-B), from the
//        solve with Psi r of both parts: at theta_b = theta^j its columns are degenerate from a
//        polynomial start
//   opt  psi_i S P r / A^j,  -phi_k S r / A^j  (the noise-free regressor; needs the true P)
// Covariance: the sandwich of estimator.hpp with the residual filter
// h = L (Nc A' + Dc B') / (Nc A^j + Dc B^j) at theta' = theta^{j+1} for theta0, or with white or
// coloured v stated, h c = L H Dc B' / (Nc A^j + Dc B^j) (rho = -(B0 / A^j) g H eps). Its
// lambda^2 comes from the IV residual e - phi delta-hat = rho + phi (dtheta - delta-hat) unless the
// update's own error is more than 10 % of it (its expectation tr(K gram K^T phi^T phi), a weak
// instrument: m1 on examples/two_mass with Psi r of both parts, whose spread was ~100 times opt's,
// had 1.5-7 times rho's energy, lambda_hat = 1.7 lambda and every interval covering theta0); then
// from the residual projected off phi's columns (noise_squares below), which is rho less its part
// along phi.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/estimator.hpp"

namespace ffrig {

/// Columns psi_i (x_b / A) for the numerator and -phi_k (x_a / A) for the denominator, A =
/// A(theta_filter): N x n_theta.
Eigen::MatrixXd rational_columns(const Basis& basis, const Eigen::VectorXd& theta_filter,
                                 const std::vector<double>& x_b, const std::vector<double>& x_a);

/// The regressor of a task at its theta^j (before L): x_b = g y, x_a = w = e + F^j g y.
Eigen::MatrixXd rational_regressor(const LoopModel& model, const TaskData& task);

/// The instrument of `method` (before lags), formed at theta_instrument (theta^j, or theta_b of
/// the bootstrap). @throws ConfigError for an instrument with no rational form.
Eigen::MatrixXd rational_instrument(const LoopModel& model, Method method, const TaskData& task,
                                    const TaskData* second, const Eigen::MatrixXd& regressor,
                                    const Eigen::VectorXd& theta_instrument);

/// The residual filter of the covariance (top of this file), L included.
TransferFunction rational_residual_filter(const LoopModel& model, const EstimatorConfig& config,
                                          const Eigen::VectorXd& theta_task,
                                          const Eigen::VectorXd& theta_next);

/// One update of a rational basis up to its covariance's filter passes: the checks, the solve of
/// (4) with its bootstrap, and the residual filter h of the sandwich.
struct RationalSolve {
  Update update;                     ///< the header and bootstrap counts (started_update)
  IvSolution solution;               ///< of the last solve
  Eigen::MatrixXd instrument;        ///< z of the last solve, lags included (N x n_z)
  double change = 0.0;               ///< the bootstrap's last relative step (INFINITY without one)
  TransferFunction residual_filter;  ///< h (rational_residual_filter at theta^j + delta)
  /// Sum of squares of rho's estimate for lambda^2: the residual e - phi delta projected off the
  /// regressor's columns, scaled by N / (N - rank): (I - P_phi)(e - phi delta) = (I - P_phi) rho
  /// whatever delta is (the relation is exact).
  double noise_squares = 0.0;
  Eigen::MatrixXd regressor_gram;  ///< phi^T phi (n x n), for the own-error share above
};
/// @throws what estimate_update throws.
RationalSolve rational_solve(const LoopModel& model, const EstimatorConfig& config,
                             const TaskData& task, const TaskData* second);

/// The signals the sandwich filters by h (from rest, filter_signal_delta_into): the unit impulse,
/// then each instrument column in reversed time (n_z + 1 signals of N samples).
std::vector<std::vector<double>> rational_sandwich_inputs(const RationalSolve& solve);

/// The update from its solve and h applied to rational_sandwich_inputs (`filtered`, same order).
Update rational_update_from(const LoopModel& model, const EstimatorConfig& config,
                            const TaskData& task, RationalSolve&& solve,
                            const std::vector<std::vector<double>>& filtered);

/// One update of a rational basis; estimate_update calls it for model.basis.rational():
/// rational_solve, h on rational_sandwich_inputs one signal at a time, rational_update_from.
/// @throws what estimate_update throws.
Update estimate_rational_update(const LoopModel& model, const EstimatorConfig& config,
                                const TaskData& task, const TaskData* second = nullptr);

}  // namespace ffrig
