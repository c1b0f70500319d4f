// The update theta^{j+1} = theta^j + theta^Delta of one task (or task pair) by instrumental
// variables, eq. (4): theta^Delta = (R_N^T W R_N)^-1 R_N^T W r_N with
// R_N = 1/N sum z^T L phi^j and r_N = 1/N sum z^T L e_m^j: the prefilter L acts on phi and e,
// never on the instrument z.
//
// Covariance. With S H = 1 and theta0 = theta^j + theta^Delta_0 the residual at the true update
// is L e - L phi theta^Delta_0 = -h eps, h = L (Cfb + Cff(theta0)) / (Cfb + Cff(theta^j)) =
// L (1 + Psi theta^Delta_0 (Cfb + Cff(theta^j))^-1): coloured unless theta^j = theta0 (the first
// updates). theta^Delta - theta^Delta_0 = K sum_t z^T(t) (-h eps)(t) with K the gain of (4), so
//   cov(theta^Delta) = lambda^2 K [sum_s w(s) w(s)^T] K^T,  w(s) = sum_{t >= s} h_{t-s} z(t)
// (z through the adjoint of h: time-reversed filtering). The tuner estimates h with theta^{j+1}
// for theta0 (it knows Cfb, Psi, theta^j and L) and lambda^2 from the residual's sum of squares:
// E sum_t rho(t)^2 = lambda^2 sum_k (N - k) h_k^2 for white eps and filters from rest. For h = 1
// this is the white-noise formula lambda_hat^2 M J M^T / N. Noise models with S H != 1 (white or
// coloured v) colour the residual by c = S H too: the residual is -h c eps. The model set gives S:
// P = 1 / Cff(theta0), so S = Cff(theta0) / (Cfb + Cff(theta0)), and with theta^{j+1} for
// theta0 the product is h c = L H Cff(theta^{j+1}) (Cfb + Cff(theta^j))^-1 (the (Cfb + Cff0)
// factors cancel). The covariance is then the same sandwich with h c for h, H the stated noise
// filter (1 for white v): exact under the stated noise model, with S's zeros at z = 1 (the
// plant's integrators) exactly where the instrument lives, which no lag window or finite AR
// model of the residual reproduces (robust_covariance.hpp).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "ffrig/instrument_table.hpp"
#include "ffrig/instruments.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/residual_diagnostics.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

struct EstimatorConfig {
  Method method = Method::kProposed;
  TransferFunction prefilter;  ///< L(q), default 1
  Eigen::MatrixXd weighting;   ///< W (n_z x n_z, symmetric positive definite); empty = I
  int instrument_lags = 0;     ///< extra delayed copies of z: n_z = n_theta (1 + lags)
  /// `prop`: stop when no entry of theta^{j+1} moves by more than this in a step, relative to
  /// max(|theta_i|, 1e3 std_i) (bootstrap_change): a parameter whose value is 0 settles too.
  double bootstrap_tolerance = 1e-10;
  /// `prop`: cap on the bootstrap steps (a warning if hit with a last step above 1e-3 std)
  int bootstrap_max_steps = 30;
  double max_condition_number = 1e10;  ///< of the scaled R_N; above it the data are refused
  /// Largest AR order of the residual's noise colour in the covariance (robust_covariance.hpp);
  /// 0: the S H = 1 sandwich (the paper's noise model assumed).
  int noise_max_order = 20;
  /// Width M of the Parzen lag window of the coloured-noise covariance (robust_covariance.hpp).
  int covariance_lag_window = 150;
  /// The stated noise model ([noise] model): with white or coloured v the covariance is the
  /// sandwich for the residual colour c = S H of the model set (top of this file); with S H = 1
  /// (or no noise) c = 1 and the residual's own AR colour decides (noise_max_order).
  NoiseModel noise_model = NoiseModel::kInverseSensitivity;
  TransferFunction noise_filter;  ///< H of coloured v ([noise] h_num / h_den); 1 otherwise
  DiagnosticsConfig diagnostics;  ///< the model-set tests of every update
};

struct Update {
  Method method = Method::kProposed;
  std::int64_t task = 0;          ///< task the update was computed from (the first, for `m2`)
  std::int64_t second_task = -1;  ///< `m2`: the task the instrument came from
  Eigen::VectorXd theta_prev;     ///< theta^j
  Eigen::VectorXd theta_next;     ///< theta^{j+1} = theta^j + delta
  Eigen::VectorXd delta;          ///< theta^Delta
  /// Data-based covariance of theta^Delta (and of theta^{j+1}) for the coloured residual of the
  /// update (see the top of this file): lambda_hat^2 K [sum w w^T] K^T.
  Eigen::MatrixXd covariance;
  Eigen::VectorXd std;       ///< sqrt(diag(covariance))
  Eigen::VectorXd ci95_low;  ///< theta_next -+ 1.96 std
  Eigen::VectorXd ci95_high;
  double condition_number = 0;  ///< of R_N with columns of z and phi scaled to unit RMS
  double residual_rms = 0;      ///< [m] RMS of L e_m - L phi theta^Delta
  double lambda_hat = 0;        ///< [m] estimate of lambda_eps (residual_rms for h = 1)
  long samples = 0;             ///< N used
  int bootstrap_steps = 0;      ///< `prop`: solves of (4) until theta^Delta settled (else 1)
  /// `prop`: the last step moved no theta_i by more than bootstrap_tolerance (bootstrap_change),
  /// or, at the step cap, by no more than 1e-3 of its std (finish_update: it cannot matter).
  /// false: a warning says by how much it did not.
  bool bootstrap_converged = true;
  int noise_order = 0;              ///< AR order of the noise colour in `covariance` (0: S H = 1)
  ModelSetDiagnostics diagnostics;  ///< the residual tests' numbers (residual_diagnostics.hpp)
  std::vector<std::string> warnings;
};

/// True for L(q) = 1 (the prefilter then changes nothing).
bool is_identity(const TransferFunction& l);
/// L(q) applied to every column, in extended precision (no-op for L = 1). The reference and the
/// fast path both prefilter with this one function, so they give the same bits.
Eigen::MatrixXd prefiltered(const TransferFunction& l, Eigen::MatrixXd m);

/// One update from task data: core's reference estimator, eq. (4) as the paper writes it, one
/// task at a time, with the instrument of config.method from the table (instrument_table.hpp).
/// For `m2`, `second` is the other task run with the same theta. The fast path
/// (fastpath/, batched_estimator.hpp) gives the same bits (tests/unit/fastpath_test.cpp).
/// @throws LengthMismatchError, NonFiniteDataError, UnstableFilterError, IllConditionedError,
///         ConfigError (e.g. `m2` without a second task, `opt` without a true plant).
Update estimate_update(const LoopModel& model, const EstimatorConfig& config, const TaskData& task,
                       const TaskData* second = nullptr);

struct IvSolution {
  Eigen::VectorXd delta;
  /// lambda_hat^2 M J_N M^T / N: the covariance for a white residual (h = 1).
  Eigen::MatrixXd covariance;
  /// K (n_theta x n_z): delta = K sum_t z^T(t) e(t), in the units of the data.
  Eigen::MatrixXd gain;
  double condition_number = 0;
  double residual_rms = 0;
};

// --- The pieces every estimator (the reference and the fast path) shares --------------------

/// The checks of one request: signal lengths, theta's size and every sample finite (the
/// fast path passes a vectorised `all_finite`; the reference looks at every sample), and for
/// an instrument of two tasks that the second exists, has as many samples and ran with the same
/// theta and reference. @throws LengthMismatchError, NonFiniteDataError, ConfigError.
void validate_request(const Instrument& instrument, const TaskData* task, const TaskData* second,
                      std::size_t n_theta,
                      bool (*all_finite)(const double* v, std::size_t n) = nullptr);
/// The reference must excite every basis function, whatever the instrument: `psi_r_rms` holds
/// the RMS of psi_i r. @throws IllConditionedError naming the first function it does not excite.
void require_excitation(const std::vector<std::string>& names, const Eigen::VectorXd& psi_r_rms,
                        std::int64_t task);
/// Column RMS values of m.
Eigen::VectorXd column_rms(const Eigen::MatrixXd& m);
/// theta^{j+1}, its std and 95% interval from the solution, the bootstrap's warning; throws
/// NonFiniteDataError for a non-finite theta^{j+1}. `change`: the bootstrap's last relative step.
void finish_update(Update& u, const TaskData& task, const IvSolution& s,
                   const Instrument& instrument, const EstimatorConfig& config, double change);
/// Largest change of theta^{j+1} between two bootstrap solves, entry i relative to
/// max(|theta_i + delta_i|, 1e3 std_i) with std the latest solve's white-residual std
/// (sqrt(diag(IvSolution::covariance))): |theta_i| alone never settles for a parameter whose
/// value is 0 (rounding of delta_i is then not small against |theta_i|), while a step far below
/// the parameter's statistical uncertainty cannot matter. Where |theta_i| > 1e3 std_i (every
/// parameter of the paper's setup) this is the relative rule.
double bootstrap_change(const Eigen::VectorXd& theta, const Eigen::VectorXd& previous_delta,
                        const Eigen::VectorXd& delta, const Eigen::VectorXd& std);
/// An upper bound, in standard deviations, of a bootstrap step whose bootstrap_change was
/// `change` (theta_next = theta + delta, std its std); infinite where a std is 0 or not finite.
double bootstrap_step_in_std(const Eigen::VectorXd& theta_next, const Eigen::VectorXd& std,
                             double change);

/// sum_k a[k] b[k] in that order: sample k into partial k mod 16, the partials added pairwise.
double interleaved_sum(const double* a, const double* b, std::size_t n);

/// The sums of (4) over the N samples, in the data's units: z^T z, z^T phi, z^T e and the
/// diagonal of phi^T phi.
struct IvSums {
  Eigen::MatrixXd zz, zphi;
  Eigen::VectorXd ze, phiphi;
};
/// The rest of the solve from the sums (the small matrices only): scaling, condition check,
/// delta; `residual_squares(delta)` returns sum_t (e - phi delta)^2 for the covariance.
IvSolution solve_iv_from_sums(
    const IvSums& sums, std::size_t n, const Eigen::MatrixXd& weighting,
    double max_condition_number, const std::vector<std::string>& names,
    const std::function<double(const Eigen::VectorXd&)>& residual_squares);
/// The solve of (4) on given regressor, instrument and error, with columns scaled to unit RMS
/// so that the answer does not depend on units. Exposed for tests and the theory code.
/// Every sum over the N samples (of z^T z, z^T phi, z^T e, phi^T phi and the squared residual)
/// is taken as 16 interleaved partial sums (sample k into partial k mod 16) added pairwise at
/// the end (interleaved_sum): one fixed order, so the same bits on every CPU and in the fast
/// path's SIMD lanes.
IvSolution solve_iv(const Eigen::MatrixXd& z, const Eigen::MatrixXd& phi, const Eigen::VectorXd& e,
                    const Eigen::MatrixXd& weighting, double max_condition_number,
                    const std::vector<std::string>& names);

/// The covariance of delta = K sum_t z^T(t) rho(t) when rho = h eps, eps white, h applied from
/// rest, and lambda^2 is estimated from the N residuals:
///   lambda_hat^2 = residual_squares / sum_k (N - k) h_k^2,
///   cov = lambda_hat^2 K [sum_s w(s) w(s)^T] K^T,  w(s) = sum_{t >= s} h_{t-s} z(t).
/// `reversed_filtered` holds in column c h applied to column c of z reversed in time (w up to
/// the order of the samples, which the sum does not see); `impulse` holds h_0 .. h_{N-1}.
/// Returns lambda_hat^2 in `lambda2` if given.
Eigen::MatrixXd sandwich_covariance(const Eigen::MatrixXd& gain,
                                    const Eigen::MatrixXd& reversed_filtered,
                                    const std::vector<double>& impulse, double residual_squares,
                                    double* lambda2 = nullptr);

/// y = h x from rest for the residual filter of an update, h = L (1 + Psi delta g) with g =
/// (Cfb + Cff(theta^j))^-1 the loop filter of the task (run in the delta-operator form, as for
/// phi), i.e. h = L (Cfb + Cff(theta^j + delta)) / (Cfb + Cff(theta^j)).
void residual_filter_applied(const Basis& basis, const TransferFunction& g,
                             const TransferFunction& prefilter, const Eigen::VectorXd& delta,
                             const std::vector<double>& x, std::vector<double>& out);

/// True if the stated noise model colours the residual by S H (white or coloured v).
bool sensitivity_coloured(NoiseModel model);
/// y = (h c) x from rest for the residual filter times the stated colour c = S H (top of this
/// file): h c = L H Psi theta_next g, run as H L x, then g (delta-operator form), then Psi
/// theta_next. `noise_filter` H is skipped when it is 1.
void coloured_residual_filter_applied(const Basis& basis, const TransferFunction& g,
                                      const TransferFunction& prefilter,
                                      const TransferFunction& noise_filter,
                                      const Eigen::VectorXd& theta_next,
                                      const std::vector<double>& x, std::vector<double>& out);

}  // namespace ffrig
