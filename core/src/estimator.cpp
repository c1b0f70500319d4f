// The reference estimator: eq. (4) of the paper one task at a time, in plain Eigen and scalar
// loops, with z from the instrument table. The fast path (fastpath/batched_estimator.cpp) must
// give these bits; it shares only the small-matrix part (solve_iv_from_sums) and the checks.
#include "ffrig/estimator.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <utility>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/model_set_analysis.hpp"
#include "ffrig/rational_estimator.hpp"
#include "ffrig/request_validation.hpp"
#include "ffrig/sandwich_sums.hpp"
#include "iv_steps.hpp"

namespace ffrig {
bool is_identity(const TransferFunction& l) { return l.order() == 0 && l.num()[0] == 1.0; }

// Applies L(q) to every column (no-op for L = 1), in extended precision.
Eigen::MatrixXd prefiltered(const TransferFunction& l, Eigen::MatrixXd m) {
  if (is_identity(l)) return m;
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    ExtendedFilter f(l);
    for (Eigen::Index k = 0; k < m.rows(); ++k) out(k, c) = f.step(m(k, c));
  }
  return out;
}
namespace {

constexpr std::size_t kPartials = 16;

// The 16 partials added pairwise: (p0 + p8) ..., then halves again.
double pairwise(double* s) {
  for (std::size_t w = kPartials / 2; w >= 1; w /= 2)
    for (std::size_t i = 0; i < w; ++i) s[i] += s[i + w];
  return s[0];
}

void require_finite(const std::vector<double>& v, const std::string& label, const char* name,
                    bool (*all_finite)(const double*, std::size_t)) {
  if (all_finite && all_finite(v.data(), v.size())) return;
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k])) throw NonFiniteDataError(label + name, static_cast<long>(k), v[k]);
}

void validate_task(const TaskData& t, std::size_t n_theta,
                   bool (*all_finite)(const double*, std::size_t)) {
  const std::size_t n = t.r.size();
  const auto label = [&] { return fmt::format("task {}", t.task); };
  if (n == 0) throw LengthMismatchError(label() + ": the task holds no samples");
  if (t.y.size() != n || t.e.size() != n)
    throw LengthMismatchError(fmt::format("{}: signal lengths differ (r {}, y {}, e {})", label(),
                                          n, t.y.size(), t.e.size()));
  if (static_cast<std::size_t>(t.theta.size()) != n_theta)
    throw LengthMismatchError(
        fmt::format("{}: theta has {} entries, the basis {}", label(), t.theta.size(), n_theta));
  for (Eigen::Index i = 0; i < t.theta.size(); ++i)
    if (!std::isfinite(t.theta[i]))
      throw NonFiniteDataError(label() + " theta", static_cast<long>(i), t.theta[i]);
  require_finite(t.r, label(), " r", all_finite);
  require_finite(t.y, label(), " y", all_finite);
  require_finite(t.e, label(), " e", all_finite);
}

std::string column_name(const std::vector<std::string>& names, Eigen::Index i) {
  const auto n = static_cast<Eigen::Index>(names.size());
  if (n == 0) return std::to_string(i);
  if (i < n) return names[static_cast<std::size_t>(i)];
  return fmt::format("{} (lag {})", names[static_cast<std::size_t>(i % n)], i / n);
}

// sum_k (e[k] - sum_i phi(k, i) d[i])^2 in interleaved_sum's order.
double residual_squares(const Eigen::VectorXd& e, const Eigen::MatrixXd& phi,
                        const Eigen::VectorXd& d) {
  double p[kPartials] = {};
  for (Eigen::Index k = 0; k < e.size(); ++k) {
    double r = e[k];
    for (Eigen::Index i = 0; i < phi.cols(); ++i) r -= phi(k, i) * d[i];
    p[static_cast<std::size_t>(k) % kPartials] += r * r;
  }
  return pairwise(p);
}

// Delayed copies of z for instrument_lags > 0 (the general criterion's extended instrument).
Eigen::MatrixXd lagged(const Eigen::MatrixXd& z, int lags) {
  return lags == 0 ? z : with_lags(z, lags);
}

}  // namespace

double interleaved_sum(const double* a, const double* b, std::size_t n) {
  double p[kPartials] = {};
  for (std::size_t k = 0; k < n; ++k) p[k % kPartials] += a[k] * b[k];
  return pairwise(p);
}

Eigen::VectorXd column_rms(const Eigen::MatrixXd& m) {
  return (m.colwise().squaredNorm() / static_cast<double>(m.rows())).cwiseSqrt().transpose();
}

void validate_request(const Instrument& instrument, const TaskData* task, const TaskData* second,
                      std::size_t n_theta, bool (*all_finite)(const double*, std::size_t)) {
  validate_request(instrument, task, second, n_theta, all_finite, ReferenceCheck::kCompare);
}

void validate_request(const Instrument& instrument, const TaskData* task, const TaskData* second,
                      std::size_t n_theta, bool (*all_finite)(const double*, std::size_t),
                      ReferenceCheck check) {
  if (!task) throw ConfigError("estimate_update: request without a task");
  validate_task(*task, n_theta, all_finite);
  if (instrument.tasks < 2) return;
  if (!second)
    throw ConfigError(
        fmt::format("{} needs a second task run with the same theta", instrument.name));
  validate_task(*second, n_theta, all_finite);
  if (second->samples() != task->samples())
    throw LengthMismatchError(fmt::format("{}: task {} has {} samples, task {} has {}",
                                          instrument.name, task->task, task->samples(),
                                          second->task, second->samples()));
  if (second->theta != task->theta)
    throw ConfigError(fmt::format("{}: tasks {} and {} ran with different theta", instrument.name,
                                  task->task, second->task));
  if (check == ReferenceCheck::kCompare && second->r != task->r)
    throw ConfigError(fmt::format("{}: tasks {} and {} ran with different references",
                                  instrument.name, task->task, second->task));
}

void require_excitation(const std::vector<std::string>& names, const Eigen::VectorXd& psi_r_rms,
                        std::int64_t task) {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (!(psi_r_rms[static_cast<Eigen::Index>(k)] > 0.0))
      throw IllConditionedError(fmt::format("task {}: the reference does not excite basis function "
                                            "'{}' (psi_{} r is identically zero)",
                                            task, names[k], names[k]),
                                INFINITY);
}

namespace {

// The scale bootstrap_change measures entry i's step against, and bootstrap_step_in_std converts
// back with: max(|value|, 1e3 std). 1e3 std: a step of tolerance x 1e3 std (1e-7 std at the
// default) cannot matter, and the bootstrap's rounding floor (z through (Cfb + Cff(theta_b))^-1,
// poles next to z = 1) lies near it; below |theta_i| for every parameter of the paper's setup
// (std / |theta| < 1e-3). An unknown std (not finite) counts as 0.
double bootstrap_scale(double value, double std) {
  constexpr double kStdMultiple = 1e3;
  const double sd = std::isfinite(std) ? kStdMultiple * std : 0.0;
  return std::max({std::abs(value), sd, 1e-300});
}

}  // namespace

double bootstrap_change(const Eigen::VectorXd& theta, const Eigen::VectorXd& previous_delta,
                        const Eigen::VectorXd& delta, const Eigen::VectorXd& std) {
  double change = 0.0;
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double scale = bootstrap_scale(theta[i] + delta[i], i < std.size() ? std[i] : 0.0);
    change = std::max(change, std::abs(delta[i] - previous_delta[i]) / scale);
  }
  return change;
}

double bootstrap_step_in_std(const Eigen::VectorXd& theta_next, const Eigen::VectorXd& std,
                             double change) {
  // A step of `change` moved entry i by at most change x bootstrap_scale, i.e. change x scale /
  // std_i standard deviations.
  double bound = 0.0;
  for (Eigen::Index i = 0; i < theta_next.size(); ++i) {
    const double sd = i < std.size() ? std[i] : 0.0;
    if (!(sd > 0.0) || !std::isfinite(sd)) return INFINITY;
    bound = std::max(bound, change * bootstrap_scale(theta_next[i], sd) / sd);
  }
  return bound;
}

void finish_update(Update& u, const TaskData& task, const IvSolution& s,
                   const Instrument& instrument, const EstimatorConfig& config, double change) {
  u.delta = s.delta;
  u.theta_next = task.theta + s.delta;
  u.covariance = s.covariance;
  u.std = s.covariance.diagonal().cwiseSqrt();
  constexpr double kZ95 = 1.959963984540054;  // two-sided 95% quantile of N(0, 1)
  u.ci95_low = u.theta_next - kZ95 * u.std;
  u.ci95_high = u.theta_next + kZ95 * u.std;
  // A bootstrap that ran to its cap has still settled if its last step cannot matter beside the
  // update's own uncertainty: at most 1e-3 std in every parameter, which moves a 95 % interval's
  // coverage by under 1.2e-4 (2 x 1e-3 x the normal density at 1.96). The tolerance asks for
  // steps near 1e-7 std, where a polynomial bootstrap gets in a few steps; a rational one's
  // rounding floor lies higher (last steps of 2e-10 to 2e-9 relative, 1e-6 std on the two-mass
  // example), and the step cap's warning was a false alarm in 4 % of its updates. The iterate
  // used is the same either way: the loop's stopping rule is unchanged, and no bit moves.
  const double step_std = bootstrap_step_in_std(u.theta_next, u.std, change);
  constexpr double kNegligibleStepStd = 1e-3;
  if (!u.bootstrap_converged && step_std <= kNegligibleStepStd) u.bootstrap_converged = true;
  // First among the warnings (the model-set tests' come before finish_update).
  if (!u.bootstrap_converged)
    u.warnings.insert(
        u.warnings.begin(),
        fmt::format("{}: the bootstrap did not settle within {} steps (last relative change {:.3g} "
                    "> tolerance {:.3g}, up to {:.3g} std); the last iterate is used",
                    instrument.name, config.bootstrap_max_steps, change, config.bootstrap_tolerance,
                    step_std));
  u.condition_number = s.condition_number;
  u.residual_rms = s.residual_rms;
  for (Eigen::Index k = 0; k < u.theta_next.size(); ++k)
    if (!std::isfinite(u.theta_next[k]))
      throw NonFiniteDataError("theta_next", static_cast<long>(k), u.theta_next[k]);
}

IvSolution solve_iv_from_sums(const IvSums& sums, std::size_t n, const Eigen::MatrixXd& weighting,
                              double max_condition_number, const std::vector<std::string>& names,
                              const std::function<double(const Eigen::VectorXd&)>& residual_sq) {
  const double N = static_cast<double>(n);
  const Eigen::Index nz = sums.zz.rows();
  // The small matrices and the SVD are this thread's scratch, assigned the same expressions:
  // the same bits, and no allocation once they have the sizes (a Monte Carlo worker solves
  // thousands of times with the same n_z and n_theta).
  thread_local Eigen::VectorXd s_phi, s_z, iz, iphi, rn, delta_s;
  thread_local Eigen::MatrixXd R, J, M;
  thread_local Eigen::JacobiSVD<Eigen::MatrixXd> svd;
  s_phi = (sums.phiphi / N).cwiseSqrt();
  s_z = (sums.zz.diagonal() / N).cwiseSqrt();
  // Scale every column to unit RMS: theta_a ~ 22 and theta_s ~ 3e-5 give columns that differ
  // by ~12 orders of magnitude, and a zero column means a basis function is not excited.
  for (Eigen::Index i = 0; i < s_phi.size(); ++i)
    if (!(s_phi[i] > 0.0) || !std::isfinite(s_phi[i]))
      throw IllConditionedError(fmt::format("regressor column phi_{} is {}", column_name(names, i),
                                            s_phi[i] > 0.0 ? "not finite" : "identically zero"),
                                INFINITY);
  for (Eigen::Index i = 0; i < s_z.size(); ++i)
    if (!(s_z[i] > 0.0) || !std::isfinite(s_z[i]))
      throw IllConditionedError(fmt::format("instrument column z_{} is {}", column_name(names, i),
                                            s_z[i] > 0.0 ? "not finite" : "identically zero"),
                                INFINITY);
  iz = s_z.cwiseInverse();
  iphi = s_phi.cwiseInverse();
  R = iz.asDiagonal() * sums.zphi * iphi.asDiagonal() / N;
  rn = iz.asDiagonal() * sums.ze / N;
  J = iz.asDiagonal() * sums.zz * iz.asDiagonal() / N;

  svd.compute(R);
  const auto& sv = svd.singularValues();
  const double cond = sv[sv.size() - 1] > 0.0 ? sv[0] / sv[sv.size() - 1] : INFINITY;
  if (!(cond <= max_condition_number)) throw IllConditionedError("solve of eq. (4)", cond);

  // M = (R^T W R)^-1 R^T W in scaled coordinates; W in scaled units is Dz W Dz.
  if (nz == s_phi.size()) {
    M = R.inverse();
  } else {
    const Eigen::MatrixXd Ws =
        weighting.size() == 0 ? Eigen::MatrixXd::Identity(nz, nz)
                              : Eigen::MatrixXd(s_z.asDiagonal() * weighting * s_z.asDiagonal());
    const Eigen::MatrixXd RtW = R.transpose() * Ws;
    M = (RtW * R).ldlt().solve(RtW);
  }
  delta_s.noalias() = M * rn;
  IvSolution out;
  out.delta = delta_s.cwiseQuotient(s_phi);
  const double lambda2 = residual_sq(out.delta) / N;
  const Eigen::MatrixXd cov_s = lambda2 * M * J * M.transpose() / N;

  out.covariance = iphi.asDiagonal() * cov_s * iphi.asDiagonal();
  out.gain = iphi.asDiagonal() * M * iz.asDiagonal() / N;
  out.condition_number = cond;
  out.residual_rms = std::sqrt(lambda2);
  return out;
}

IvSolution solve_iv(const Eigen::MatrixXd& z, const Eigen::MatrixXd& phi, const Eigen::VectorXd& e,
                    const Eigen::MatrixXd& weighting, double max_condition_number,
                    const std::vector<std::string>& names) {
  const Eigen::Index n = phi.rows(), nz = z.cols(), nt = phi.cols();
  if (z.rows() != n || e.size() != n)
    throw LengthMismatchError(
        fmt::format("solve_iv: z has {} rows, phi {}, e {}", z.rows(), n, e.size()));
  if (nz < nt) throw ConfigError(fmt::format("n_z = {} must be >= n_theta = {}", nz, nt));
  // R_N = 1/N sum z^T phi, r_N = 1/N sum z^T e (and z^T z for the covariance), sum by sum.
  const auto N = static_cast<std::size_t>(n);
  const auto sum = [&](const double* a, const double* b) { return interleaved_sum(a, b, N); };
  IvSums s;
  s.zz.resize(nz, nz);
  s.zphi.resize(nz, nt);
  s.ze.resize(nz);
  s.phiphi.resize(nt);
  for (Eigen::Index i = 0; i < nz; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j)
      s.zz(i, j) = s.zz(j, i) = sum(z.col(i).data(), z.col(j).data());
    for (Eigen::Index j = 0; j < nt; ++j) s.zphi(i, j) = sum(z.col(i).data(), phi.col(j).data());
    s.ze[i] = sum(z.col(i).data(), e.data());
  }
  for (Eigen::Index j = 0; j < nt; ++j) s.phiphi[j] = sum(phi.col(j).data(), phi.col(j).data());
  return solve_iv_from_sums(s, N, weighting, max_condition_number, names,
                            [&](const Eigen::VectorXd& d) { return residual_squares(e, phi, d); });
}

Eigen::MatrixXd sandwich_covariance(const Eigen::MatrixXd& gain,
                                    const Eigen::MatrixXd& reversed_filtered,
                                    const std::vector<double>& impulse, double residual_squares,
                                    double* lambda2) {
  const auto n = static_cast<std::size_t>(reversed_filtered.rows());
  if (impulse.size() != n || gain.cols() != reversed_filtered.cols())
    throw LengthMismatchError(
        fmt::format("sandwich_covariance: {} filtered samples, {} impulse samples, gain {}x{}, "
                    "{} instrument columns",
                    n, impulse.size(), gain.rows(), gain.cols(), reversed_filtered.cols()));
  const Eigen::MatrixXd s = reversed_filtered.transpose() * reversed_filtered;
  return sandwich_from_sums(gain, s, residual_squares, impulse_energy(impulse), lambda2);
}

double impulse_energy(const std::vector<double>& impulse) {
  // E sum_t rho(t)^2 = lambda^2 sum_t sum_{k <= t} h_k^2 = lambda^2 sum_k (N - k) h_k^2.
  const std::size_t n = impulse.size();
  double energy = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    energy += static_cast<double>(n - k) * impulse[k] * impulse[k];
  return energy;
}

Eigen::MatrixXd sandwich_from_sums(const Eigen::MatrixXd& gain, const Eigen::MatrixXd& gram,
                                   double residual_squares, double energy, double* lambda2) {
  const double l2 = residual_squares / energy;
  if (lambda2) *lambda2 = l2;
  return l2 * gain * gram * gain.transpose();
}

void residual_filter_applied(const Basis& basis, const TransferFunction& g,
                             const TransferFunction& prefilter, const Eigen::VectorXd& delta,
                             const std::vector<double>& x, std::vector<double>& out) {
  // Scratch, reused from call to call (one call per instrument column of every update).
  thread_local std::vector<double> a, b;
  thread_local Eigen::MatrixXd psi_b;
  if (is_identity(prefilter)) {
    a = x;
  } else {
    a.resize(x.size());
    ExtendedFilter f(prefilter);
    for (std::size_t k = 0; k < x.size(); ++k) a[k] = f.step(x[k]);
  }
  filter_signal_delta_into(g, a, b);
  basis_applied_into(basis, b.data(), b.size(), psi_b);
  out.resize(x.size());
  Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size())) =
      Eigen::Map<const Eigen::VectorXd>(a.data(), static_cast<Eigen::Index>(a.size())) +
      psi_b * delta;
}

bool sensitivity_coloured(NoiseModel model) {
  return model == NoiseModel::kWhite || model == NoiseModel::kColoured;
}

void coloured_residual_filter_applied(const Basis& basis, const TransferFunction& g,
                                      const TransferFunction& prefilter,
                                      const TransferFunction& noise_filter,
                                      const Eigen::VectorXd& theta_next,
                                      const std::vector<double>& x, std::vector<double>& out) {
  thread_local std::vector<double> a, b;  // scratch, reused from call to call
  thread_local Eigen::MatrixXd psi_b;
  a = x;
  for (const TransferFunction* f : {&prefilter, &noise_filter}) {
    if (is_identity(*f)) continue;
    ExtendedFilter e(*f);
    for (double& v : a) v = e.step(v);
  }
  filter_signal_delta_into(g, a, b);
  basis_applied_into(basis, b.data(), b.size(), psi_b);
  out.resize(x.size());
  Eigen::Map<Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size())) =
      psi_b * theta_next;
}

Update estimate_update(const LoopModel& model, const EstimatorConfig& config, const TaskData& task,
                       const TaskData* second) {
  // Cff = B/A: the relation filtered by 1/A(theta^j), its own regressor and instruments.
  if (model.basis.rational()) return estimate_rational_update(model, config, task, second);
  const Instrument& instrument = ffrig::instrument(config.method);
  const std::vector<std::string> names = model.basis.names();
  validate_request(instrument, &task, second, model.basis.size());
  if (config.instrument_lags < 0) throw ConfigError("instrument_lags must be >= 0");
  // The reference must excite every basis function, whatever the instrument.
  require_excitation(names, column_rms(basis_applied(model.basis, task.r)), task.task);

  // The regressor phi^j = Psi (Cfb + Cff^j)^-1 y_m and the error, both through L.
  const TransferFunction g = inverse_loop_filter(model, task.theta);
  const Eigen::MatrixXd phi = prefiltered(config.prefilter, basis_filtered(model.basis, g, task.y));
  const Eigen::Map<const Eigen::VectorXd> e_m(task.e.data(),
                                              static_cast<Eigen::Index>(task.e.size()));
  const Eigen::VectorXd e = prefiltered(config.prefilter, e_m);

  Update u = internal::started_update(config, instrument, task, second);

  // Eq. (4) with z formed at theta^j, and a bootstrapped instrument (Sect. V-B, Step 3-4) at
  // theta^j + theta^Delta until theta^Delta settles.
  const auto instrument_at = [&](const Eigen::VectorXd& theta) {
    return lagged(instrument.form({model, task, second, phi, theta}), config.instrument_lags);
  };
  Eigen::MatrixXd z;
  double change = INFINITY;
  IvSolution s = internal::bootstrapped_solve(instrument_at, phi, e, config, instrument, names,
                                              task.theta, u, z, change);

  // The covariance for the coloured residual h eps, h = L (1 + Psi delta g) (estimator.hpp):
  // h's impulse response and h on every column of z reversed in time.
  const std::size_t n = task.samples();
  thread_local std::vector<double> x, hx, impulse;  // scratch, reused from update to update
  thread_local Eigen::MatrixXd reversed_filtered;
  // With white or coloured v stated, h c for h (estimator.hpp).
  const bool coloured = sensitivity_coloured(config.noise_model);
  const Eigen::VectorXd theta_next = task.theta + s.delta;
  const auto filter = [&](const std::vector<double>& in, std::vector<double>& out) {
    if (coloured)
      coloured_residual_filter_applied(model.basis, g, config.prefilter, config.noise_filter,
                                       theta_next, in, out);
    else
      residual_filter_applied(model.basis, g, config.prefilter, s.delta, in, out);
  };
  x.assign(n, 0.0);
  x[0] = 1.0;
  filter(x, impulse);
  reversed_filtered.resize(static_cast<Eigen::Index>(n), z.cols());
  for (Eigen::Index c = 0; c < z.cols(); ++c) {
    for (std::size_t k = 0; k < n; ++k) x[k] = z(static_cast<Eigen::Index>(n - 1 - k), c);
    filter(x, hx);
    reversed_filtered.col(c) =
        Eigen::Map<const Eigen::VectorXd>(hx.data(), static_cast<Eigen::Index>(n));
  }
  // The residual tests and the noise colour from the data (robust_covariance.hpp).
  const NoiseColour colour = analyse_model_set(model, config, instrument, task, s.delta, z, u);
  double lambda2 = 0.0;
  const double squares = s.residual_rms * s.residual_rms * static_cast<double>(n);
  s.covariance = sandwich_covariance(s.gain, reversed_filtered, impulse, squares, &lambda2);
  if (colour.order() > 0 && !coloured)
    s.covariance = coloured_sandwich(colour, s.gain, reversed_filtered);
  u.lambda_hat = std::sqrt(lambda2);
  finish_update(u, task, s, instrument, config, change);
  return u;
}

}  // namespace ffrig
