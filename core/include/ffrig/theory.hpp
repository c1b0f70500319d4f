// Table I in code, generalised to every update. The asymptotic covariance of theta^Delta for
// instrument z (not prefiltered), regressor L phi_r (phi_r = Psi (Cfb + Cff^j)^-1 y_r, the
// noise-free regressor of the true system) and the residual the update sees at its limit:
//   L e - L phi theta^Delta_* = L G_* e_v,  G_* = 1 + Psi theta^Delta_* (Cfb + Cff(theta^j))^-1,
// e_v = -S H eps the noise part of the servo error. With theta^j = theta0 and S H = 1 this is
// -eps (white) and the result is eq. (6), P_IV = lambda^2 R^-1 J R^-T; elsewhere it is the
// sandwich  N lambda^2 K [sum_s w(s) w(s)^T] K^T  with w = z through the adjoint of
// h = L G_* S H and K = (R^T W R)^-1 R^T W / N, R = 1/N sum z^T L phi_r (estimator.hpp).
// cov(theta_hat) ~ P_IV / N.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

struct TheoryPoint {
  /// theta^j the task ran with: sets phi_r, the residual filter and the noise in `m2`'s
  /// instrument.
  Eigen::VectorXd theta_task;
  /// theta at which `prop` builds its instrument (theta^j + theta^Delta once bootstrapped).
  Eigen::VectorXd theta_instrument;
  /// theta^j + theta^Delta_*, where the update goes (theta0 for the exact plant); empty:
  /// theta_task, i.e. the converged loop of Table I with its white residual.
  Eigen::VectorXd theta_limit;
  /// A rational basis: the loop's own noise-free task run at theta_task (its r, y and e as the
  /// rig's loop computes them); phi_r is then that task's regressor (rational_regressor), the
  /// code the estimator runs on the data. Without it phi_r is formed from the true plant's
  /// S P r and S r, whose transfer-function products in double round S's zeros at z = 1: 8.6e-6
  /// (relative) in the denominator columns of examples/two_mass, which `m1`'s earlier, weak
  /// instrument (Psi r of both parts) turns into a std 24 % too large. Unused for a polynomial
  /// basis.
  const TaskData* noise_free_task = nullptr;
  /// A polynomial basis: phi_r = Psi S P r as basis_filtered(basis, process_sensitivity(model),
  /// r) forms it, if the caller has it (the same for every theta: a study's Table I at every
  /// iteration forms it once); null, or of another size: formed here.
  const Eigen::MatrixXd* phi_r = nullptr;
};

/// What besides the instrument sets the covariance: the estimator's prefilter, extended
/// instruments and weighting, and the noise model (S H from the true plant and H).
struct TheorySettings {
  TransferFunction prefilter;  ///< L
  Eigen::MatrixXd weighting;   ///< W; empty = I
  int instrument_lags = 0;
  NoiseModel noise = NoiseModel::kInverseSensitivity;
  TransferFunction h;  ///< H for NoiseModel::kColoured
};

/// P_IV of `method` for reference r and noise level lambda, with z's noise-free limit as the
/// method's row of the instrument table forms it (Instrument::theory); nullopt for a row without
/// one (`ls`, whose estimate is biased and whose spread Table I does not give). An instrument
/// whose z carries a second task's noise (`m2`) adds the covariance of that noise,
/// lambda^2 sum_d q(d) q(d)^T with q the cross-correlation of h and the impulse response of
/// Psi (Cfb + Cff(theta_task))^-1 S H. Zero for NoiseModel::kNone.
/// @throws ConfigError without a true plant in `model`; UnstableFilterError.
std::optional<Eigen::MatrixXd> asymptotic_covariance(Method method, const LoopModel& model,
                                                     const std::vector<double>& r, double lambda,
                                                     const TheoryPoint& at,
                                                     const TheorySettings& settings = {});

}  // namespace ffrig
