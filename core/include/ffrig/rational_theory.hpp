// Table I for a rational basis Cff = B/A (rational_estimator.hpp): the asymptotic covariance of
// an update with z's noise-free limit, the noise-free regressor
//   phi_r = [psi_i S P r / A^j, -phi_k S r / A^j]   (g y_r = S P r and w_r = F0 S P r = S r)
// and the residual filter of the estimator's covariance at theta_limit for theta0:
//   N lambda^2 K [sum_s w(s) w(s)^T] K^T,  K = R^-1,  R = sum z^T L phi_r.
// At theta^j = theta0 with S H = 1 the residual is eps (white) and this is eq. (6),
// lambda^2 R^-1 J R^-T. theory.hpp's asymptotic_covariance calls it for a rational basis.
// m2's instrument is the second task's regressor phi_r + k eps_2 (k: rational_regressor on the
// noise alone, y = S H eps_2, e = -y), and its covariance adds theory.cpp's second-task term with
// that k (second_task_noise.hpp).
// phi_r is best the loop's own noise-free task through rational_regressor (TheoryPoint::
// noise_free_task): analytically the same columns, but the loop runs P with its integrators
// divided out exactly (realize_with_integrators), while S = 1 / (1 + P Cfb) formed from P's
// double coefficients has its zeros at z = 1 off by the rounding (the example's den(1) =
// -8.9e-16, not 0), so S r carries a part of r itself: 8.6e-6 (relative) in the denominator
// columns of examples/two_mass, which m1's weak instrument turned into a std 24 % too large.
#pragma once

#include <optional>
#include <string>

#include "ffrig/theory.hpp"

namespace ffrig {

/// Why Table I does not apply to `method` for a rational basis, or "" where it does.
std::string rational_theory_unavailable(Method method);

/// P_IV of `method` for a rational basis; nullopt where rational_theory_unavailable() says why.
/// @throws ConfigError without a true plant; UnstableFilterError.
std::optional<Eigen::MatrixXd> rational_asymptotic_covariance(Method method, const LoopModel& model,
                                                              const std::vector<double>& r,
                                                              double lambda, const TheoryPoint& at,
                                                              const TheorySettings& settings);

}  // namespace ffrig
