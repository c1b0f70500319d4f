#include "ffrig/estimator.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"

namespace ffrig {

const char* method_name(Method method) {
  switch (method) {
    case Method::kLeastSquares:
      return "ls";
    case Method::kMethod1:
      return "m1";
    case Method::kMethod2:
      return "m2";
    case Method::kProposed:
      return "prop";
    case Method::kOptimal:
      return "opt";
  }
  return "?";
}

Method parse_method(const std::string& name) {
  for (Method m : {Method::kLeastSquares, Method::kMethod1, Method::kMethod2, Method::kProposed,
                   Method::kOptimal})
    if (name == method_name(m)) return m;
  throw ConfigError("unknown method '" + name + "' (valid: ls, m1, m2, prop, opt)");
}

int tasks_per_update(Method method) { return method == Method::kMethod2 ? 2 : 1; }

namespace {

Eigen::Map<const Eigen::VectorXd> as_vector(const std::vector<double>& v) {
  return {v.data(), static_cast<Eigen::Index>(v.size())};
}

void require_finite(const std::vector<double>& v, const std::string& name) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k])) throw NonFiniteDataError(name, static_cast<long>(k), v[k]);
}

void validate_task(const TaskData& t, std::size_t n_theta, const std::string& label) {
  const std::size_t n = t.r.size();
  if (n == 0) throw LengthMismatchError(label + ": the task holds no samples");
  if (t.y.size() != n || t.e.size() != n)
    throw LengthMismatchError(fmt::format("{}: signal lengths differ (r {}, y {}, e {})", label, n,
                                          t.y.size(), t.e.size()));
  if (static_cast<std::size_t>(t.theta.size()) != n_theta)
    throw LengthMismatchError(
        fmt::format("{}: theta has {} entries, the basis {}", label, t.theta.size(), n_theta));
  for (Eigen::Index i = 0; i < t.theta.size(); ++i)
    if (!std::isfinite(t.theta[i]))
      throw NonFiniteDataError(label + " theta", static_cast<long>(i), t.theta[i]);
  require_finite(t.r, label + " r");
  require_finite(t.y, label + " y");
  require_finite(t.e, label + " e");
}

Eigen::VectorXd column_rms(const Eigen::MatrixXd& m) {
  return (m.colwise().squaredNorm() / static_cast<double>(m.rows())).cwiseSqrt().transpose();
}

bool is_identity(const TransferFunction& l) { return l.order() == 0 && l.num()[0] == 1.0; }

// Applies L(q) to every column (no-op for L = 1).
Eigen::MatrixXd prefiltered(const TransferFunction& l, Eigen::MatrixXd m) {
  if (is_identity(l)) return m;
  Eigen::MatrixXd out(m.rows(), m.cols());
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    ExtendedFilter f(l);
    for (Eigen::Index k = 0; k < m.rows(); ++k) out(k, c) = f.step(m(k, c));
  }
  return out;
}

std::string column_name(const std::vector<std::string>& names, Eigen::Index i) {
  const auto n = static_cast<Eigen::Index>(names.size());
  if (n == 0) return std::to_string(i);
  if (i < n) return names[static_cast<std::size_t>(i)];
  return fmt::format("{} (lag {})", names[static_cast<std::size_t>(i % n)], i / n);
}

}  // namespace

namespace {

// Sum of a[k] b[k] with four partial sums: four independent chains instead of one.
double dot(const double* a, const double* b, Eigen::Index n) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  Eigen::Index k = 0;
  for (; k + 4 <= n; k += 4) {
    s0 += a[k] * b[k];
    s1 += a[k + 1] * b[k + 1];
    s2 += a[k + 2] * b[k + 2];
    s3 += a[k + 3] * b[k + 3];
  }
  for (; k < n; ++k) s0 += a[k] * b[k];
  return (s0 + s1) + (s2 + s3);
}

}  // namespace

IvSolution solve_iv(const Eigen::MatrixXd& z, const Eigen::MatrixXd& phi, const Eigen::VectorXd& e,
                    const Eigen::MatrixXd& weighting, double max_condition_number,
                    const std::vector<std::string>& names) {
  const Eigen::Index n = phi.rows();
  if (z.rows() != n || e.size() != n)
    throw LengthMismatchError(
        fmt::format("solve_iv: z has {} rows, phi {}, e {}", z.rows(), n, e.size()));
  if (z.cols() < phi.cols())
    throw ConfigError(fmt::format("n_z = {} must be >= n_theta = {}", z.cols(), phi.cols()));
  const double N = static_cast<double>(n);
  const Eigen::Index nz = z.cols(), nt = phi.cols();
  // The sums of eq. (4) straight from the columns (no scaled copies of the N-row matrices);
  // scaling to unit RMS is applied to the small matrices afterwards, which is the same thing.
  Eigen::MatrixXd Jraw(nz, nz), Rraw(nz, nt);
  Eigen::VectorXd rraw(nz), s_phi(nt);
  for (Eigen::Index i = 0; i < nz; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j)
      Jraw(i, j) = Jraw(j, i) = dot(z.col(i).data(), z.col(j).data(), n);
    for (Eigen::Index j = 0; j < nt; ++j) Rraw(i, j) = dot(z.col(i).data(), phi.col(j).data(), n);
    rraw[i] = dot(z.col(i).data(), e.data(), n);
  }
  for (Eigen::Index j = 0; j < nt; ++j)
    s_phi[j] = std::sqrt(dot(phi.col(j).data(), phi.col(j).data(), n) / N);
  const Eigen::VectorXd s_z = (Jraw.diagonal() / N).cwiseSqrt();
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
  const Eigen::VectorXd iz = s_z.cwiseInverse(), iphi = s_phi.cwiseInverse();
  const Eigen::MatrixXd R = iz.asDiagonal() * Rraw * iphi.asDiagonal() / N;
  const Eigen::VectorXd rn = iz.asDiagonal() * rraw / N;
  const Eigen::MatrixXd J = iz.asDiagonal() * Jraw * iz.asDiagonal() / N;

  Eigen::JacobiSVD<Eigen::MatrixXd> svd(R);
  const auto& sv = svd.singularValues();
  const double cond = sv[sv.size() - 1] > 0.0 ? sv[0] / sv[sv.size() - 1] : INFINITY;
  if (!(cond <= max_condition_number)) throw IllConditionedError("solve of eq. (4)", cond);

  // M = (R^T W R)^-1 R^T W in scaled coordinates; W in scaled units is Dz W Dz.
  Eigen::MatrixXd M;
  if (z.cols() == phi.cols()) {
    M = R.inverse();
  } else {
    const Eigen::MatrixXd Ws =
        weighting.size() == 0 ? Eigen::MatrixXd::Identity(z.cols(), z.cols())
                              : Eigen::MatrixXd(s_z.asDiagonal() * weighting * s_z.asDiagonal());
    const Eigen::MatrixXd RtW = R.transpose() * Ws;
    M = (RtW * R).ldlt().solve(RtW);
  }
  const Eigen::VectorXd delta_s = M * rn;
  const Eigen::VectorXd delta = delta_s.cwiseQuotient(s_phi);
  // Residual e - phi delta, one pass, no N-row temporary.
  double res2 = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    double r = e[k];
    for (Eigen::Index j = 0; j < nt; ++j) r -= phi(k, j) * delta[j];
    res2 += r * r;
  }
  const double lambda2 = res2 / N;
  const Eigen::MatrixXd cov_s = lambda2 * M * J * M.transpose() / N;

  IvSolution out;
  out.delta = delta;
  out.covariance = iphi.asDiagonal() * cov_s * iphi.asDiagonal();
  out.condition_number = cond;
  out.residual_rms = std::sqrt(lambda2);
  return out;
}

struct EstimatorCacheAccess {
  static std::vector<double> model_key(const LoopModel& model) {
    std::vector<double> k;
    auto add = [&](const Polynomial& p) {
      k.push_back(static_cast<double>(p.size()));
      k.insert(k.end(), p.coefficients().begin(), p.coefficients().end());
    };
    add(model.feedback.num());
    add(model.feedback.den());
    for (const auto& f : model.basis.functions()) add(f.psi);
    if (model.true_plant) {
      add(model.true_plant->num());
      add(model.true_plant->den());
    }
    return k;
  }
  // Brings the cache up to date for r and the model; returns it.
  static EstimatorCache& refresh(EstimatorCache& c, const LoopModel& model,
                                 const std::vector<double>& r) {
    std::vector<double> key = model_key(model);
    if (c.r_ != r || c.key_ != key || c.psi_r_.rows() == 0) {
      c.r_ = r;
      c.key_ = std::move(key);
      c.psi_r_ = basis_applied(model.basis, r);
      c.psi_r_rms_ = column_rms(c.psi_r_);
      c.optimal_.resize(0, 0);
    }
    return c;
  }
  static const Eigen::MatrixXd& psi_r(const EstimatorCache& c) { return c.psi_r_; }
  static const Eigen::VectorXd& psi_r_rms(const EstimatorCache& c) { return c.psi_r_rms_; }
  static const Eigen::MatrixXd& optimal(EstimatorCache& c, const LoopModel& model) {
    if (c.optimal_.rows() == 0)
      c.optimal_ = basis_filtered(model.basis, process_sensitivity(model), c.r_);
    return c.optimal_;
  }
};

Update estimate_update(const LoopModel& model, const EstimatorConfig& config, const TaskData& task,
                       const TaskData* second) {
  EstimatorCache cache;
  return estimate_update(model, config, task, second, cache);
}

Update estimate_update(const LoopModel& model, const EstimatorConfig& config, const TaskData& task,
                       const TaskData* second, EstimatorCache& cache) {
  const std::size_t nt = model.basis.size();
  validate_task(task, nt, fmt::format("task {}", task.task));
  if (config.method == Method::kMethod2) {
    if (!second) throw ConfigError("m2 needs a second task run with the same theta");
    validate_task(*second, nt, fmt::format("task {}", second->task));
    if (second->samples() != task.samples())
      throw LengthMismatchError(fmt::format("m2: task {} has {} samples, task {} has {}", task.task,
                                            task.samples(), second->task, second->samples()));
    if (second->theta != task.theta)
      throw ConfigError(
          fmt::format("m2: tasks {} and {} ran with different theta", task.task, second->task));
    if (second->r != task.r)
      throw ConfigError(fmt::format("m2: tasks {} and {} ran with different references", task.task,
                                    second->task));
  }
  const std::vector<std::string> names = model.basis.names();

  // The reference must excite every basis function, whatever the instrument.
  EstimatorCacheAccess::refresh(cache, model, task.r);
  const Eigen::MatrixXd& psi_r = EstimatorCacheAccess::psi_r(cache);
  const Eigen::VectorXd& psi_r_rms = EstimatorCacheAccess::psi_r_rms(cache);
  for (std::size_t i = 0; i < nt; ++i)
    if (!(psi_r_rms[static_cast<Eigen::Index>(i)] > 0.0))
      throw IllConditionedError(fmt::format("task {}: the reference does not excite basis function "
                                            "'{}' (psi_{} r is identically zero)",
                                            task.task, names[i], names[i]),
                                INFINITY);

  const TransferFunction g = inverse_loop_filter(model, task.theta);
  const bool plain = is_identity(config.prefilter) && config.instrument_lags == 0;
  const Eigen::MatrixXd phi = prefiltered(config.prefilter, basis_filtered(model.basis, g, task.y));
  const Eigen::VectorXd e = prefiltered(config.prefilter, as_vector(task.e));

  // With L = 1 and no lags the instrument is the raw signal: no copy.
  Eigen::MatrixXd z_scratch;
  auto instrument = [&](const Eigen::MatrixXd& raw) -> const Eigen::MatrixXd& {
    if (plain) return raw;
    z_scratch = with_lags(prefiltered(config.prefilter, raw), config.instrument_lags);
    return z_scratch;
  };
  auto solve = [&](const Eigen::MatrixXd& z) {
    return solve_iv(z, phi, e, config.weighting, config.max_condition_number, names);
  };

  Update u;
  u.method = config.method;
  u.task = task.task;
  u.theta_prev = task.theta;
  u.samples = static_cast<long>(task.samples());
  u.bootstrap_steps = 1;
  IvSolution s;
  switch (config.method) {
    case Method::kLeastSquares:
      s = solve(with_lags(phi, config.instrument_lags));
      break;
    case Method::kMethod1:
      s = solve(instrument(psi_r));
      break;
    case Method::kMethod2:
      u.second_task = second->task;
      s = solve(instrument(basis_filtered(model.basis, g, second->y)));
      break;
    case Method::kOptimal:
      s = solve(instrument(EstimatorCacheAccess::optimal(cache, model)));
      break;
    case Method::kProposed: {
      // Sect. V-B: Step 1-2 with the instrument at theta^j, then Step 3-4 repeated with the
      // instrument at theta^j + theta^Delta until theta^Delta settles.
      s = solve(instrument(basis_filtered(model.basis, g, task.r)));
      u.bootstrap_converged = false;
      double change = INFINITY;
      while (u.bootstrap_steps < config.bootstrap_max_steps) {
        const Eigen::VectorXd theta_b = task.theta + s.delta;
        IvSolution next = solve(
            instrument(basis_filtered(model.basis, inverse_loop_filter(model, theta_b), task.r)));
        ++u.bootstrap_steps;
        change = 0.0;
        for (std::size_t i = 0; i < nt; ++i) {
          const auto ii = static_cast<Eigen::Index>(i);
          const double scale = std::max(std::abs(task.theta[ii] + next.delta[ii]), 1e-300);
          change = std::max(change, std::abs(next.delta[ii] - s.delta[ii]) / scale);
        }
        s = std::move(next);
        if (change <= config.bootstrap_tolerance) {
          u.bootstrap_converged = true;
          break;
        }
      }
      if (!u.bootstrap_converged)
        u.warnings.push_back(fmt::format(
            "prop: the bootstrap did not settle within {} steps (last relative change {:.3g} > "
            "tolerance {:.3g}); the last iterate is used",
            config.bootstrap_max_steps, change, config.bootstrap_tolerance));
      break;
    }
  }
  u.delta = s.delta;
  u.theta_next = task.theta + s.delta;
  u.covariance = s.covariance;
  u.std = s.covariance.diagonal().cwiseSqrt();
  constexpr double kZ95 = 1.959963984540054;  // two-sided 95% quantile of N(0, 1)
  u.ci95_low = u.theta_next - kZ95 * u.std;
  u.ci95_high = u.theta_next + kZ95 * u.std;
  u.condition_number = s.condition_number;
  u.residual_rms = s.residual_rms;
  for (std::size_t i = 0; i < nt; ++i)
    if (!std::isfinite(u.theta_next[static_cast<Eigen::Index>(i)]))
      throw NonFiniteDataError("theta_next", static_cast<long>(i),
                               u.theta_next[static_cast<Eigen::Index>(i)]);
  return u;
}

void estimate_updates(const LoopModel& model, const EstimatorConfig& config,
                      const UpdateRequest* requests, std::size_t count, EstimatorCache& cache,
                      UpdateAttempt* out) {
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = UpdateAttempt{};
    try {
      out[i].update = estimate_update(model, config, *requests[i].task, requests[i].second, cache);
    } catch (const Error&) {
      out[i].error = std::current_exception();
    }
  }
}

}  // namespace ffrig
