// Core-internal: the signals of the multi-axis relation with rational entries Cff_ab = B/A
// (mimo_estimator.hpp, "Rational entries"). Multiplying entry (a, b)'s part of
// (F0 - F^j) y by A0 = A^j + Phi da and filtering by 1 / A^j, as the one-axis rational estimator
// does (rational_estimator.hpp), gives
//   x_ab = sum_i psi_i (y_b / A^j) db_i - sum_k phi_k (W_ab / A^j) da_k,   W_ab = F0_ab y_b,
// and W_ab from the data: F^j_ab y_b + (M e)_a less the other entries of row a at the current
// estimate, (M e)_a = ((Cfb + F^j) e)_a = X_a - (F0 v)_a. Channel c's columns are G_ca applied
// to those inputs in slot a. Alone in its row, the entry's W needs no estimate and the relation
// is exact and linear in theta^Delta. Beside polynomial entries o the row's relation, multiplied
// by A0 / A^j, is
//   (M e)_a = Psi db y_a / A^j - Phi da W'_a / A^j + sum_o (A0 / A^j) psi_o y_o dtheta_o,
// W'_a = (M e)_a + F^j_ab y_a, bilinear in theta^Delta (da times dtheta_o): no single linear
// solve from theta^j is exact. Linearised at the estimate (Newton) its da columns take W at the
// estimate, the other entries' columns (A_b / A^j) psi_o y_o, and a constant (newton_moved);
// the estimator iterates to the exact fixed point (quadratically: noise-free 1e-7 after one
// task from a rigid-body start, where the fixed-point iteration on W alone stalled 0.13-1.8
// off). With several rational entries in a row, W at the estimate is iterated (not Newton).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/mimo_stage.hpp"
#include "mimo_loop_inverse.hpp"

namespace ffrig::internal {

using Signals = std::vector<std::vector<double>>;

/// Per entry of Cff: the signal its numerator columns filter and, for a rational entry, the one
/// its denominator columns filter (empty for a polynomial entry).
struct EntryInputs {
  Signals num, den;
};

/// True if a rational entry shares its row of Cff with another entry (W needs the estimate).
bool rational_shares_row(const CffStructure& cff);

/// Columns (entry e, function i) in channel c: psi_i G_{c,row} num_e, -phi_k G_{c,row} den_e;
/// g null: G = I (channel row only).
Eigen::MatrixXd rational_stacked_columns(const MimoLoopModel& m, const LoopInverse* g,
                                         const EntryInputs& in, std::size_t N);

/// The stacked regressor (before L) of a task's y and e at theta^j, W with the other entries of
/// a row at theta^j + step: channel c's column of (entry e = (a, b), function i) is
/// psi_i G_ca (y_b / A^j), or (A_s,b / A^j_s) psi_i G_ca y_b for a polynomial entry in a row
/// with one rational entry s (Newton), and -phi_k G_ca W_ab / A^j. Formed as the one-axis
/// rational regressor forms its own (rational_estimator.cpp): each column one delta-operator
/// filter in long double per measured signal, G = (Cfb + Cff^j)^-1 as adj(Q) D / det(Q) in delta
/// (delta_inverse, mimo_exact_stage.hpp), rounded to double once (delta_column_into). Through
/// LoopInverse's double steps (y / A^j, then G sample by sample, then the FIR psi_i, whose snap
/// amplifies a double signal's rounding by 1 / (omega Ts)^4) a noise-free first update stayed
/// 8e-9 (1e-7 beside a coupling entry) from theta0.
Eigen::MatrixXd rational_regressor_columns(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                                           const Signals& y, const Signals& e,
                                           const Eigen::VectorXd& step);
/// G times Newton's constant of each row that holds one rational entry s beside polynomial ones
/// (the other rows' part is 0), formed as rational_regressor_columns forms a column: the
/// relation multiplied by A0 / A^j of s is bilinear in theta^Delta, (A0 - A^j) / A^j
/// (F0_ao - F^j_ao) y_o; linearised at the estimate `step` its columns are
/// rational_regressor_columns' (W at the estimate, the other entries' y_o scaled by A_b / A^j)
/// and G times this, at the estimate, is added to e.
Signals newton_moved(const MimoLoopModel& m, const Eigen::VectorXd& theta_j, const Signals& y,
                     const Eigen::VectorXd& step);
/// Psi r for both parts: r_b / A^j (prop's bootstrap start; m1's at A^j = 1).
EntryInputs reference_inputs(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                             const Signals& r);
/// m1's: the loop dropped, the task's own feedforward kept: num_e = r_b / A^j, den_e =
/// F^j_ab r_b / A^j (as one axis's loop_dropped_instrument, rational_estimator.cpp).
EntryInputs loop_dropped_inputs(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                                const Signals& r);
/// prop's at theta_b: y^ = r - G_b (F_b - F^j) r, num_e = y^_b / A^j, den_e = F_b,ab y^_b / A^j.
EntryInputs predicted_inputs(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                             const Eigen::VectorXd& theta_b, const LoopInverse& g_b,
                             const Signals& r);

/// out_d = sum_c h_cd x_c for h = L G D (F' + Cfb) (S H = I) or L H G D F' (`coloured`), with
/// D = diag(1 + sum over row a's rational entries of (A' - A^j) / A^j), F' = Cff(theta_next):
/// rho = -G D F0 v with F0 v = (F0 + Cfb) eps or F0 H eps. gt = (Cfb + Cff^j)^-T.
void rational_residual_adjoint(const MimoLoopModel& m, const LoopInverse& gt,
                               const TransferFunction& prefilter,
                               const TransferFunction& noise_filter, bool coloured,
                               const Eigen::VectorXd& theta_j, const Eigen::VectorXd& theta_next,
                               const Signals& x, Signals& out);

}  // namespace ffrig::internal
