// The update's residual whitened by the colour ffrig already knows (issue 31), for the model-set
// tests (residual_diagnostics.hpp).
//
// The covariance (estimator.hpp) rests on this: under the model set, at the true update, the
// residual rho = e - phi theta^Delta_0 (the prefilter L, applied to both, drops out) is -G0 eps
// with eps white and
//   G = (Cfb + Cff(theta0)) / (Cfb + Cff(theta^j)) . c,   c = S H the stated noise colour:
//   c = 1 (S H = 1: the paper's model), c = H Cff(theta0) / (Cfb + Cff(theta0)) (white v: H = 1,
//   coloured v: H the [noise] filter; S from the model set P = 1 / Cff(theta0)).
// The first factor is the first update's colour (SPEC, "Statistics traps"); the covariance
// takes G with theta^{j+1} for theta0 (residual_filter_applied / coloured_residual_filter_
// applied). The whitened residual is G^-1 rho with the same G, formed without the unstable
// pieces cancelling numerically. With u = Cfb e + Cff(theta^j) r (the plant input the loop
// applied) and F1 = Cff(theta^{j+1}):
//   (Cfb + Cff(theta^j)) rho = u - F1 y   (exact: e = r - y),
// so G^-1 rho = Q (u - F1 y) with
//   Q = (Cfb + F1)^-1                 for S H = 1 (then Q (u - F1 y) = e - Psi delta g1 r, the
//                                      model set's output error of residual_diagnostics.hpp),
//   Q = 1 / (H F1)                    for white or coloured v (a model output error
//                                      H^-1 (y - u / F1): 1 / F1 holds the plant's
//                                      integrators, applied to u, whose zeros match them).
// Q never holds the controller's integrator, so nothing cancels numerically beyond the basis'
// differences. Under the null (plant in the model set, noise as stated) w = Q (u - F1 y) is
//   w = -(G0 / G1) eps + B (theta^Delta_0 - theta^Delta),   B = Q Psi y (one column per psi_i):
// exactly affine in theta^Delta. Its least-squares part along B is taken out (generalised least
// squares: this removes the estimate's own error whatever the first update's filter is), with B
// formed from the model's reference-driven output y_hat = (Cfb + Cff(theta^j)) / (Cfb + F1) r
// instead of y: y's noise part S v makes Q Psi y correlated with eps (errors in variables: on the
// own stage with coloured v the projection took ~20 of N degrees of freedom of eps instead of
// n_theta); the difference B - B_hat is first order in the estimate's error and multiplies it,
// so it leaves a second-order term. G0 / G1 = 1 + O(theta^{j+1} - theta0) is 1 to within the
// estimate's relative error (~1e-4 here, far below 1 / sqrt(N)): what is left is eps less
// n_theta of N degrees of freedom.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/instruments.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/task_data.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// Q above for the stated noise model at theta^{j+1}; `noise_filter` is H (coloured v only).
/// @throws UnstableFilterError if (Cfb + Cff(theta^{j+1}))^-1 is unstable (S H = 1), or if
/// 1 / Cff(theta^{j+1}) has a pole outside the unit circle beyond the basis' differences at z = 1
/// (white / coloured v); ConfigError if Q is not causal.
TransferFunction whitening_filter(const LoopModel& model, NoiseModel noise_model,
                                  const TransferFunction& noise_filter,
                                  const Eigen::VectorXd& theta_next);

/// 1 / (H f) for a feedforward numerator f (Cff = f, or the rational B(theta^{j+1})): Q of white
/// or coloured v. @throws UnstableFilterError if 1 / f has a pole outside the unit circle beyond
/// the basis' differences at z = 1; ConfigError if f's q^0 coefficient is 0.
TransferFunction inverse_feedforward_numerator(const Polynomial& f, const TransferFunction& h);

/// G^-1 x from rest for a sequence x: (Cfb + Cff(theta^j)) Q x. For tests and for reading the
/// derivation; the data path (whitened_residual) uses the identity above instead.
std::vector<double> whiten_sequence(const LoopModel& model, NoiseModel noise_model,
                                    const TransferFunction& noise_filter,
                                    const Eigen::VectorXd& theta, const Eigen::VectorXd& theta_next,
                                    const std::vector<double>& x);

/// w less its least-squares part along B (above), from the task's r, y, e and theta^Delta.
/// @throws as whitening_filter.
std::vector<double> whitened_residual(const LoopModel& model, NoiseModel noise_model,
                                      const TransferFunction& noise_filter, const TaskData& task,
                                      const Eigen::VectorXd& delta);

}  // namespace ffrig
