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
// coloured v) colour the residual by S H too, which the tuner cannot know without a plant model:
// there the data-based covariance is not calibrated (README, "Statistics").
#pragma once

#include <Eigen/Core>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/instruments.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

/// The instruments compared in ffrig (docs/paper-setup.md's table).
enum class Method {
  kLeastSquares,  ///< `ls`: z = phi^j (biased under noise)
  kMethod1,       ///< `m1`: z = Psi r (Boeren & Oomen 2013)
  kMethod2,       ///< `m2`: z = phi of a second task with the same Cff (van der Meulen 2008)
  kProposed,      ///< `prop`: z = Psi (Cfb + Cff^j + Cff^Delta)^-1 r, bootstrapped (Sect. V-B)
  kOptimal,       ///< `opt`: z = phi_r^j, noise-free; needs the true plant (benchmark)
};

/// "ls", "m1", "m2", "prop", "opt".
const char* method_name(Method method);
/// @throws ConfigError naming the valid methods.
Method parse_method(const std::string& name);
/// Tasks of data one update consumes (2 for `m2`, else 1).
int tasks_per_update(Method method);

struct EstimatorConfig {
  Method method = Method::kProposed;
  TransferFunction prefilter;  ///< L(q), default 1
  Eigen::MatrixXd weighting;   ///< W (n_z x n_z, symmetric positive definite); empty = I
  int instrument_lags = 0;     ///< extra delayed copies of z: n_z = n_theta (1 + lags)
  /// `prop`: stop when no entry of theta^{j+1} moves by more than this, relative, in a step.
  double bootstrap_tolerance = 1e-10;
  int bootstrap_max_steps = 30;        ///< `prop`: cap on the bootstrap steps (a warning if hit)
  double max_condition_number = 1e10;  ///< of the scaled R_N; above it the data are refused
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
  bool bootstrap_converged = true;
  std::vector<std::string> warnings;
};

/// What estimate_update(s) may keep between calls: the signals that depend on the reference and
/// the loop model only (Psi r for `m1` and the excitation check, Psi S P r for `opt`), one entry
/// per distinct reference of the last call, recomputed whenever r (compared sample by sample)
/// or the model (compared coefficient by coefficient) differs from the cached ones. Not
/// thread-safe: one per session or per batch of sessions.
class EstimatorCache {
 public:
  EstimatorCache() = default;

 private:
  friend struct EstimatorCacheAccess;
  struct Entry {
    std::vector<double> r;
    Eigen::MatrixXd psi_r;
    Eigen::VectorXd psi_r_rms;
    Eigen::MatrixXd optimal;  // Psi S P r, empty until `opt` asks for it
  };
  std::vector<double> key_;      // model coefficients the entries were computed with
  std::vector<double> scratch_;  // the model's key of the current call (no allocation)
  std::vector<Entry> entries_;
};

/// One update from task data. For `m2`, `second` is the other task run with the same theta.
/// Implemented as estimate_updates with one request.
/// @throws LengthMismatchError, NonFiniteDataError, UnstableFilterError, IllConditionedError,
///         ConfigError (e.g. `m2` without a second task, `opt` without a true plant).
Update estimate_update(const LoopModel& model, const EstimatorConfig& config, const TaskData& task,
                       const TaskData* second = nullptr);
/// The same, reusing what `cache` holds for this reference and model (same results).
Update estimate_update(const LoopModel& model, const EstimatorConfig& config, const TaskData& task,
                       const TaskData* second, EstimatorCache& cache);

/// One update of a batch: the task and, for `m2` only, the second task run with the same theta.
/// The pointers must stay valid during the call.
struct UpdateRequest {
  const TaskData* task = nullptr;
  const TaskData* second = nullptr;  ///< `m2` only
};
/// The outcome of one request: exactly one of `update` and `error` is set; `error` holds the
/// typed exception estimate_update would have thrown for that request alone.
struct UpdateAttempt {
  std::optional<Update> update;
  std::exception_ptr error;
};

/// Everything of the model an update depends on besides the task data, as numbers, appended to
/// `key` (allocation-free once `key` has grown).
void append_model_key(const LoopModel& model, std::vector<double>& key);
/// The model and the estimator settings as numbers: tasks whose keys are equal can share one
/// estimate_updates batch.
std::vector<double> estimation_key(const LoopModel& model, const EstimatorConfig& config);

/// Updates of several independent tasks with the same model and estimator config (e.g. the
/// realizations of a Monte Carlo study in lockstep); lane i's result is bit for bit what
/// estimate_update gives for request i alone. An error in one lane (bad data, unstable filter,
/// ill-conditioned) is that lane's error only. The filter passes of all lanes (and, inside a
/// lane, phi's and the first `prop` instrument's, or `m2`'s two y's) run side by side in SIMD
/// lanes; `prop` lanes that settle early drop out of the later bootstrap steps, so each stops
/// exactly where it would alone. `out` must hold `count` entries; it is overwritten. Throws
/// nothing but std::bad_alloc.
void estimate_updates(const LoopModel& model, const EstimatorConfig& config,
                      const UpdateRequest* requests, std::size_t count, EstimatorCache& cache,
                      UpdateAttempt* out);

/// The solve of (4) on given regressor, instrument and error, with columns scaled to unit RMS
/// so that the answer does not depend on units. Exposed for tests and the theory code.
/// Every sum over the N samples (of z^T z, z^T phi, z^T e, phi^T phi and the squared residual)
/// is taken as 16 interleaved partial sums (sample k into partial k mod 16) added pairwise at
/// the end: vectorised, and the same bits on every CPU.
struct IvSolution {
  Eigen::VectorXd delta;
  /// lambda_hat^2 M J_N M^T / N: the covariance for a white residual (h = 1).
  Eigen::MatrixXd covariance;
  /// K (n_theta x n_z): delta = K sum_t z^T(t) e(t), in the units of the data.
  Eigen::MatrixXd gain;
  double condition_number = 0;
  double residual_rms = 0;
};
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

}  // namespace ffrig
