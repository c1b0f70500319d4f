// Table I in code: the asymptotic covariance P_IV = lambda^2 R^-1 J R^-T (eq. 6) of each
// instrument, with R = E z^T phi_r and J = E z^T z evaluated on the noise-free regressor
// phi_r = Psi S P r of the true system. cov(theta_hat) ~ P_IV / N. Assumes S H = 1, so that
// the residual at convergence is the white eps (Sect. III-A).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "ffrig/estimator.hpp"

namespace ffrig {

struct TheoryPoint {
  /// theta^j the task ran with: sets the noise in `m2`'s instrument.
  Eigen::VectorXd theta_task;
  /// theta at which `prop` builds its instrument (theta^j + theta^Delta once bootstrapped).
  Eigen::VectorXd theta_instrument;
};

/// P_IV of `method` for reference r and noise level lambda; nullopt for `ls`, whose estimate is
/// biased and whose spread Table I does not give. `m2` adds to J the covariance of its
/// instrument's own noise, lambda^2 sum_k g_k g_k^T, g the impulse response of
/// Psi (Cfb + Cff(theta_task))^-1.
/// @throws ConfigError without a true plant in `model`.
std::optional<Eigen::MatrixXd> asymptotic_covariance(Method method, const LoopModel& model,
                                                     const std::vector<double>& r, double lambda,
                                                     const TheoryPoint& at);

}  // namespace ffrig
