// The IV update of every theta of a multi-axis stage from one task of every axis (issue 26).
//
// The relation. With y = P u + v, u = Cfb e + Cff^j r and Cff(theta0) P = I (the model set),
// multiplying the loop by F0 = Cff(theta0) gives (F0 + Cfb) y = (Cfb + F^j) r + F0 v, so
//   e = G (F0 - F^j) y - G F0 v,   G = (Cfb + F^j)^-1 (n x n),
// linear in theta^Delta = theta0 - theta^j: channel c's error is
//   e_c = sum_entries (a, b) sum_i [psi_i G_ca y_b] theta^Delta_ab,i + rho_c.
// The regressor stacks the channels (rows c N .. c N + N - 1 are axis c), one column per
// parameter in theta's order (mimo_stage.hpp), and eq. (4) is solved on the stacked data: the
// paper's solve, with sums over every channel. For one axis, G = (Cfb + Cff^j)^-1 and this is
// the SISO relation; estimate_mimo_update then runs the SISO estimator itself (same bits).
//
// The instruments (noise-free stand-ins for the columns psi_i G_ca y_b; L never acts on z):
//   ls    the regressor itself (biased under noise);
//   m1    psi_i r_b in channel a only (the loop dropped: G -> I, y -> r);
//   m2    the regressor of a second task run with the same theta and r;
//   prop  psi_i G_ca y^_b with y^ = r - G_b (F(theta_b) - F^j) r, the noise-free output the
//         model at theta_b = theta^j + theta^Delta predicts (G_b = (Cfb + F(theta_b))^-1),
//         bootstrapped as in the SISO case;
//   opt   psi_i G_ca y0_b with y0 the noise-free output of the true stage (a benchmark).
// For one axis, g y^ = g (r - G_b Psi Delta r) = G_b r: prop's SISO instrument.
//
// The covariance. With v = (I + P Cfb) eps (S H = I) the residual is
//   rho = -(I + G (F0 - F^j)) eps,  h = L (I + G Psi Delta)  (n x n),
// white at theta^j = theta0; with v = H eps (white or coloured v) h = L H G F0. theta^{j+1}
// stands in for theta0. theta^Delta - theta^Delta_0 = K sum_c sum_t z_c(t) rho_c(t), so
//   cov = K [sum_d lambda_d^2 sum_s w_d(s) w_d(s)^T] K^T,  w_d(s) = sum_c sum_{t>=s} h_cd,t-s
//   z_c(t),
// and the lambda_d^2 of the axes solve E sum_t rho_c^2 = sum_d lambda_d^2 sum_k (N - k) h_cd,k^2,
// one equation per channel. For h = I this is the white-noise formula with a lambda per axis.
#pragma once

#include <optional>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/mimo_loop.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/theory.hpp"

namespace ffrig {

struct MimoUpdate {
  /// theta^j, theta^{j+1}, the covariance and intervals of the stacked theta; lambda_hat the
  /// root mean square of the axes' lambda_hat; residual_rms over every channel.
  Update update;
  std::vector<double> lambda_hat;    ///< [m] per axis
  std::vector<double> residual_rms;  ///< [m] per axis: RMS of L e_c - L phi_c theta^Delta
};

/// One update of every theta from one task of every axis (and a second for `m2`). One axis:
/// the SISO estimator (estimate_update) on that axis, bit for bit (a rational entry included).
/// More axes: the stacked relation above with the instruments ls, m1, m2, prop and opt; the
/// model-set diagnostics and the residual's AR colour (noise_max_order) are SISO only.
/// Rational entries Cff_ab = B/A (core/src/mimo_rational_columns.hpp): each entry's columns
/// filtered by its 1 / A^j, the denominator's through W_ab = F0_ab y_b from the data, the
/// instruments carried over as for one axis (m1: Psi r / A^j; prop: bootstrapped from m1's solve;
/// opt: the noise-free task's y0 and e0), two steps of refinement, and where a rational entry
/// shares its row with polynomial entries, Newton's iteration on the row's relation, which is
/// bilinear in theta^Delta (A0's da times the other entries' steps), at most 30 passes until a
/// pass moves no parameter by 1e-8 of itself (mimo_rational_columns.hpp, newton_moved); a row
/// with several rational entries repeats the solve with W at the estimate. The residual filter is h
/// = L G D (F' + Cfb), D = diag(A'/A^j summed over the row). A task whose A(theta^j) of some entry
/// is unstable is refused (UnstableFilterError).
/// @throws LengthMismatchError, NonFiniteDataError, UnstableFilterError, IllConditionedError,
///         ConfigError (an instrument not defined for several axes, `m2` without a second task,
///         `opt` without the true stage).
MimoUpdate estimate_mimo_update(const MimoLoopModel& model, const EstimatorConfig& config,
                                const MimoTaskData& task, const MimoTaskData* second = nullptr);

/// The stacked relation for any number of axes, one axis included (there it is the SISO
/// relation computed through the MIMO code: the same bits as estimate_update for ls, m1 and m2
/// without the AR colour, noise_max_order = 0; prop and opt form the same z another way).
MimoUpdate estimate_mimo_update_stacked(const MimoLoopModel& model, const EstimatorConfig& config,
                                        const MimoTaskData& task,
                                        const MimoTaskData* second = nullptr);

/// Table I's analogue: the asymptotic covariance of theta^Delta (of theta_hat itself, not
/// scaled by N) for `method` from the noise-free regressor of the true stage, the noise-free
/// instrument and the residual filter at theta_limit, with noise level lambda[d] on axis d.
/// nullopt for `ls` (biased) and `m2` (its second-task noise term is not derived for several
/// axes). @throws ConfigError without the true stage.
std::optional<Eigen::MatrixXd> mimo_asymptotic_covariance(Method method, const MimoLoopModel& model,
                                                          const std::vector<std::vector<double>>& r,
                                                          const std::vector<double>& lambda,
                                                          const TheoryPoint& at,
                                                          const TheorySettings& settings = {});

/// The one-axis LoopModel and TaskData of a one-axis stage (what estimate_mimo_update hands
/// the SISO estimator). @throws ConfigError unless the stage has one axis.
LoopModel siso_loop_model(const MimoLoopModel& model);
TaskData siso_task(const MimoTaskData& task);

}  // namespace ffrig
