// Model-set diagnostics of one update, from its data (issue 17, item 4; issue 31): system
// identification's residual analysis for the feedforward model set.
//
// The residual tested is the update's residual whitened by the colour the stated noise model and
// the first update's filter give it, less its part along the whitened regressors
// (residual_whitening.hpp): under the null (plant in the model set, noise as stated) it is the
// white eps less n_theta of N degrees of freedom, at the first update and once converged, for
// S H = 1, white and coloured v alike. Three tests make the model-set alarm; its level alpha
// (DiagnosticsConfig::level) is split evenly over them (Bonferroni: the alarm as a whole rejects
// a plant in the model set with probability <= alpha):
//   - whiteness: Ljung-Box Q = N (N + 2) sum_{k=1}^{m} rho_k^2 / (N - k), chi^2 with m degrees
//     of freedom (the whitening filter is known up to theta^{j+1}, whose relative error is far
//     below 1 / sqrt(N), and the n_theta projected regressors are r-driven: neither costs a
//     degree of freedom to first order), at level alpha / 3;
//   - cross-correlation of it with each instrument column z_i and with r at lags 0 .. M:
//     s(tau) = sum_t w(t) x(t - tau) / (sigma ||x||) is N(0, <= 1) under the null (w white and
//     independent of the deterministic x; the projection only shrinks it), and the largest |s|
//     over the lags (and columns) is compared with the Bonferroni bound
//     z_{1 - alpha / (3 . 2 (M + 1) n)} (conservative: the lags are correlated), at level
//     alpha / 3 for the instrument and alpha / 3 for r;
//   - with an expected noise level lambda (the [noise] section's: the whitened residual is -eps
//     under every stated noise model): RMS / lambda outside [1 / k, k] (k = rms_ratio_limit, a
//     gross check: the level is the user's statement, not a measurement; the RMS's own sampling
//     error is 1 / sqrt(2 N) relative).
// Each failed test adds a warning with its numbers and what to do about it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/instruments.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

struct DiagnosticsConfig {
  bool enabled = true;
  double level = 0.01;            ///< alpha of the model-set alarm (alpha / 3 for each test)
  int whiteness_lags = 20;        ///< m of Ljung-Box
  int correlation_lags = 50;      ///< M: cross-correlation lags 0 .. M
  double expected_noise_rms = 0;  ///< [m] lambda of eps; 0: no level check
  double rms_ratio_limit = 1.5;   ///< k of the level check
};

/// The numbers of the diagnostics (all from the data of one update).
struct ModelSetDiagnostics {
  bool computed = false;
  double residual_rms = 0;                ///< [m] RMS of the whitened residual
  double expected_rms = 0;                ///< [m] the expected level (0: not given)
  double whiteness_q = 0;                 ///< Ljung-Box Q of the whitened residual
  int whiteness_dof = 0;                  ///< m
  double whiteness_p = 1;                 ///< P(chi^2 > Q)
  double xcorr_bound = 0;                 ///< Bonferroni bound on |s| over the instrument
  double xcorr_reference_bound = 0;       ///< the same for r
  Eigen::VectorXd xcorr_instrument;       ///< max_tau |s| per instrument column
  Eigen::Index xcorr_instrument_lag = 0;  ///< lag of the largest over all columns
  double xcorr_reference = 0;             ///< max_tau |s| with r
  Eigen::Index xcorr_reference_lag = 0;
};

/// The model set's closed-loop output error at theta^{j+1}, eps_hat = e - W beta with
/// W = Psi (Cfb + Cff(theta^{j+1}))^-1 r and beta the least-squares fit: -S H eps under the model
/// set at theta^{j+1} = theta0. The covariance's AR noise colour is fitted to it
/// (robust_covariance.hpp); the tests use the whitened residual instead. @throws
/// UnstableFilterError if (Cfb + Cff(theta^{j+1}))^-1 is unstable.
std::vector<double> model_set_output_error(const LoopModel& model, const TaskData& task,
                                           const Eigen::VectorXd& delta);

/// The tests on the whitened residual `w` (residual_whitening.hpp) with the instrument z
/// (N x n_z) and r; appends one warning per failed test to `warnings` (prefixed by `who`).
ModelSetDiagnostics diagnose_residual(const std::vector<double>& w, const Eigen::MatrixXd& z,
                                      const std::vector<double>& r,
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
