// Model-set diagnostics of one update, from its data (issue 17, item 4): system
// identification's residual analysis for the feedforward model set.
//
// The residual analysed is the model set's closed-loop output error at theta^{j+1},
//   e_m - W theta^Delta,  W = Psi (Cfb + Cff(theta^{j+1}))^-1 r
// (it equals y_model(r) - y: (Cfb + Cff^j) / (Cfb + Cff^{j+1}) = 1 - Psi theta^Delta
// (Cfb + Cff^{j+1})^-1), less its part along the columns of W: eps_hat = e_m - W beta with beta
// the least-squares fit. If P = 1 / (Psi theta0) and theta^{j+1} = theta0 the output error is
// -S H eps + W (theta^Delta_0 - theta^Delta): noise plus the estimate's own error, a smooth
// r-driven term that is not noise and would look like colour (m1's first update: its error is
// large); the projection removes it, and n_theta of N degrees of freedom of the noise. What
// stays is noise only, independent of r, with no trace of the plant or of the prefilter. Its AR
// noise model A eps_hat = eta (robust_covariance.hpp) gives the prediction errors eta, white if the
// stage is in the model set and the noise is stationary. Three tests, each at level alpha:
//   - whiteness: Ljung-Box Q = N (N + 2) sum_{k=1}^{m} rho_k^2 / (N - k) of eta, chi^2 with
//     m - p degrees of freedom (p the AR order);
//   - cross-correlation of eta with A z_i (each instrument column) and with A r at lags
//     0 .. M: under the null s(tau) = sum_t eta(t) x(t - tau) / (sigma_eta ||x||) is N(0, 1)
//     (eta white and independent of the deterministic x), and the largest |s| over the lags is
//     compared with the Bonferroni bound z_{1 - alpha / (2 (M + 1))} (conservative: the lags
//     are correlated);
//   - with an expected noise level lambda (the [noise] section's, for S H = 1, where eps_hat
//     = -eps): RMS(eps_hat) / lambda outside [1 / k, k] (k = rms_ratio_limit, a gross check: the
//     level is the user's statement, not a measurement; the RMS's own sampling error is
//     1 / sqrt(2 N) relative).
// Each failed test adds a warning with its numbers.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/instruments.hpp"
#include "ffrig/robust_covariance.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

struct DiagnosticsConfig {
  bool enabled = true;
  double level = 0.01;            ///< alpha of each test
  int whiteness_lags = 20;        ///< m of Ljung-Box
  int correlation_lags = 50;      ///< M: cross-correlation lags 0 .. M
  int noise_max_order = 20;       ///< largest AR order of the noise model (BIC picks)
  double expected_noise_rms = 0;  ///< [m] lambda of eps for S H = 1; 0: no level check
  double rms_ratio_limit = 1.5;   ///< k of the level check
};

/// The numbers of the diagnostics (all from the data of one update).
struct ModelSetDiagnostics {
  bool computed = false;
  double residual_rms = 0;                ///< [m] RMS of eps_hat
  double expected_rms = 0;                ///< [m] the expected level (0: not given)
  int noise_order = 0;                    ///< p of A
  double whiteness_q = 0;                 ///< Ljung-Box Q of eta
  int whiteness_dof = 0;                  ///< m - p
  double whiteness_p = 1;                 ///< P(chi^2 > Q)
  double xcorr_bound = 0;                 ///< Bonferroni bound on |s|
  Eigen::VectorXd xcorr_instrument;       ///< max_tau |s| per instrument column
  Eigen::Index xcorr_instrument_lag = 0;  ///< lag of the largest over all columns
  double xcorr_reference = 0;             ///< max_tau |s| with r
  Eigen::Index xcorr_reference_lag = 0;
};

/// eps_hat of the update (see above): one filter pass of r through the loop filter at
/// theta^{j+1}. @throws UnstableFilterError if (Cfb + Cff(theta^{j+1}))^-1 is unstable.
std::vector<double> model_set_output_error(const LoopModel& model, const TaskData& task,
                                           const Eigen::VectorXd& delta);

/// The tests on eps_hat with the instrument z (N x n_z) and r; appends one warning per failed
/// test to `warnings` (prefixed by `who`). `colour` is eps_hat's fitted AR model.
ModelSetDiagnostics diagnose_residual(const std::vector<double>& eps_hat, const NoiseColour& colour,
                                      const Eigen::MatrixXd& z, const std::vector<double>& r,
                                      const std::vector<std::string>& z_names,
                                      const DiagnosticsConfig& config, const std::string& who,
                                      std::vector<std::string>& warnings);

/// Two instruments' intervals for the same parameters: the largest
/// |theta_a - theta_b| / sqrt(std_a^2 + std_b^2) over the parameters (independent estimates;
/// for two estimates from the same data it is conservative only if they are positively
/// correlated, which they are: both see the same noise). Above z_{1 - alpha / (2 n)}: disagree.
struct Disagreement {
  double statistic = 0;  ///< the largest normalised difference
  Eigen::Index parameter = 0;
  double bound = 0;  ///< the Bonferroni bound at alpha
  bool disagree = false;
};
Disagreement instruments_disagree(const Eigen::VectorXd& theta_a, const Eigen::VectorXd& std_a,
                                  const Eigen::VectorXd& theta_b, const Eigen::VectorXd& std_b,
                                  double alpha = 0.01);

}  // namespace ffrig
