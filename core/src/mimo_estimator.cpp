// The reference estimator of a multi-axis stage: eq. (4) on the stacked channels of one task of
// every axis (mimo_estimator.hpp), in plain Eigen and the SISO estimator's shared pieces (the
// solve, its bootstrap, the filters). One axis runs the SISO estimator.
#include "ffrig/mimo_estimator.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <utility>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "iv_steps.hpp"
#include "mimo_loop_inverse.hpp"
#include "mimo_rational_columns.hpp"

namespace ffrig {
namespace {

using Signals = std::vector<std::vector<double>>;

// Rows c N .. c N + N - 1 of a stacked matrix: axis c.
Eigen::MatrixXd::RowsBlockXpr block(Eigen::MatrixXd& m, std::size_t c, std::size_t n) {
  return m.middleRows(static_cast<Eigen::Index>(c * n), static_cast<Eigen::Index>(n));
}

// Column (entry e, function i) in channel c = psi_i G_{c,row_e} x_{col_e} with G = M^-1 (one
// solve per entry: x_{col_e} in slot row_e); g null: G = I (channel row_e only, x unfiltered).
// The SISO basis_filtered for one axis.
Eigen::MatrixXd stacked_columns(const MimoLoopModel& m, const internal::LoopInverse* g,
                                const Signals& x) {
  const std::size_t n = m.axes(), N = x[0].size();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n * N),
                                              static_cast<Eigen::Index>(m.cff.size()));
  thread_local Eigen::MatrixXd psi;
  Signals in(n), through;
  for (std::size_t e = 0; e < m.cff.entries().size(); ++e) {
    const CffEntry& entry = m.cff.entries()[e];
    if (g) {
      for (auto& v : in) v.clear();
      in[entry.row] = x[entry.col];
      g->apply(in, through);
    }
    for (std::size_t c = 0; c < n; ++c) {
      // A diagonal G (or G = I) leaves the other channels at 0.
      if ((!g || g->diagonal()) && c != entry.row) continue;
      basis_applied_into(entry.basis, g ? through[c].data() : x[entry.col].data(), N, psi);
      block(out, c, N).middleCols(static_cast<Eigen::Index>(m.cff.offset(e)), psi.cols()) = psi;
    }
  }
  return out;
}

// L on every column of every channel, each channel from rest.
Eigen::MatrixXd prefiltered_channels(const TransferFunction& l, Eigen::MatrixXd m, std::size_t n,
                                     std::size_t N) {
  if (is_identity(l)) return m;
  for (std::size_t c = 0; c < n; ++c) block(m, c, N) = prefiltered(l, block(m, c, N));
  return m;
}

// The extended instrument of every channel: `lags` delayed copies within the channel.
Eigen::MatrixXd lagged_channels(const Eigen::MatrixXd& z, int lags, std::size_t n, std::size_t N) {
  if (lags == 0) return z;
  Eigen::MatrixXd out(z.rows(), z.cols() * (lags + 1));
  for (std::size_t c = 0; c < n; ++c)
    out.middleRows(static_cast<Eigen::Index>(c * N), static_cast<Eigen::Index>(N)) = with_lags(
        z.middleRows(static_cast<Eigen::Index>(c * N), static_cast<Eigen::Index>(N)), lags);
  return out;
}

// y^ = r - G_b (F(theta^j + step) - F^j) r: the output the model at theta^j + step predicts
// for the loop run at theta^j (r - G_b (Cfb + F_b - Cfb - F^j) r, exactly).
Signals predicted_output(const MimoLoopModel& m, const internal::LoopInverse& g_b,
                         const Eigen::VectorXd& step, const Signals& r) {
  const std::size_t n = m.axes(), N = r[0].size();
  Signals df(n, std::vector<double>(N, 0.0)), through;
  std::vector<double> f;
  for (std::size_t e = 0; e < m.cff.entries().size(); ++e) {
    const CffEntry& entry = m.cff.entries()[e];
    filter_signal_into(TransferFunction::fir(entry.basis.feedforward(m.cff.entry_theta(step, e))),
                       r[entry.col], f);
    for (std::size_t k = 0; k < N; ++k) df[entry.row][k] += f[k];
  }
  g_b.apply(df, through);
  Signals y = r;
  for (std::size_t c = 0; c < n; ++c)
    for (std::size_t k = 0; k < N; ++k) y[c][k] -= through[c][k];
  return y;
}

// The noise-free output of the true stage for the loop run at theta.
Signals noise_free_output(const MimoLoopModel& m, const Signals& r, const Eigen::VectorXd& theta) {
  if (!m.true_plant)
    throw ConfigError("the optimal instrument needs the true stage P, which this model lacks");
  MimoNoise quiet{NoiseModel::kNone, std::vector<double>(m.axes(), 0.0), {}};
  MimoLoop loop(*m.true_plant, m, quiet, r, 0);
  MimoTaskData out;
  loop.run_task(theta, 0, 0, out);
  return out.y;
}

// The residual filter h (mimo_estimator.hpp) through its adjoint: out_d = sum_c h_cd x_c with
// h = L (I + G Psi coef) (S H = I), or L H G Psi coef with `coloured` (white or coloured v).
// Since the entries are scalar filters, sum_c G_ca x_c = (G^T x)_a: one solve with M^T.
struct ResidualFilter {
  const MimoLoopModel& model;
  const internal::LoopInverse& gt;  // (Cfb + Cff^j)^-T
  const TransferFunction& prefilter;
  const TransferFunction& noise_filter;
  bool coloured;
  Eigen::VectorXd coef;  // theta^Delta, or theta^{j+1} with `coloured`
  // Rational entries: theta^j and theta^{j+1} (mimo_rational_columns.hpp's h); else null.
  const Eigen::VectorXd* rational_task = nullptr;
  Eigen::VectorXd rational_next = Eigen::VectorXd();

  void adjoint(const Signals& x, Signals& out) const {
    if (rational_task) {
      internal::rational_residual_adjoint(model, gt, prefilter, noise_filter, coloured,
                                          *rational_task, rational_next, x, out);
      return;
    }
    thread_local Eigen::MatrixXd psi;
    const std::size_t n = model.axes(), N = x[0].size();
    Signals a = x, v;
    for (auto& s : a)
      for (const TransferFunction* f : {&prefilter, &noise_filter}) {
        if (is_identity(*f) || (f == &noise_filter && !coloured)) continue;
        ExtendedFilter e(*f);
        for (double& value : s) value = e.step(value);
      }
    gt.apply(a, v);
    out.resize(n);
    for (std::size_t d = 0; d < n; ++d) {
      out[d].assign(N, 0.0);
      Eigen::Map<Eigen::VectorXd> o(out[d].data(), static_cast<Eigen::Index>(N));
      if (!coloured) o = Eigen::Map<const Eigen::VectorXd>(a[d].data(), o.size());
      for (std::size_t e = 0; e < model.cff.entries().size(); ++e) {
        const CffEntry& entry = model.cff.entries()[e];
        if (entry.col != d) continue;
        basis_applied_into(entry.basis, v[entry.row].data(), N, psi);
        o += psi * model.cff.entry_theta(coef, e);
      }
    }
  }
};

// h_{c,d} for every d: the impulse in channel c through the adjoint.
Signals impulses_from(const ResidualFilter& h, std::size_t c, std::size_t N) {
  Signals x(h.model.axes(), std::vector<double>(N, 0.0)), out;
  x[c][0] = 1.0;
  h.adjoint(x, out);
  return out;
}

// W_d for every d: column j = sum_c h_cd applied to z_c's column j reversed in time (w_d up to
// the order of the samples, which the sums do not see).
std::vector<Eigen::MatrixXd> reversed_through(const ResidualFilter& h, const Eigen::MatrixXd& z,
                                              std::size_t N) {
  const std::size_t n = h.model.axes();
  std::vector<Eigen::MatrixXd> w(n, Eigen::MatrixXd(static_cast<Eigen::Index>(N), z.cols()));
  Signals x(n, std::vector<double>(N)), hx;
  for (Eigen::Index j = 0; j < z.cols(); ++j) {
    for (std::size_t c = 0; c < n; ++c)
      for (std::size_t k = 0; k < N; ++k)
        x[c][k] = z(static_cast<Eigen::Index>(c * N + N - 1 - k), j);
    h.adjoint(x, hx);
    for (std::size_t d = 0; d < n; ++d)
      w[d].col(j) = Eigen::Map<const Eigen::VectorXd>(hx[d].data(), static_cast<Eigen::Index>(N));
  }
  return w;
}

// lambda_d^2 of every axis from the channels' residual squares:
// E sum_t rho_c(t)^2 = sum_d lambda_d^2 sum_k (N - k) h_cd,k^2. `clipped`: a negative solution
// was set to 0.
Eigen::VectorXd noise_levels(const ResidualFilter& h, const Eigen::VectorXd& squares, std::size_t N,
                             bool& clipped) {
  const auto n = static_cast<Eigen::Index>(h.model.axes());
  Eigen::MatrixXd energy(n, n);
  for (Eigen::Index c = 0; c < n; ++c) {
    const Signals hk = impulses_from(h, static_cast<std::size_t>(c), N);
    for (Eigen::Index d = 0; d < n; ++d) {
      double s = 0.0;
      for (std::size_t k = 0; k < N; ++k)
        s += static_cast<double>(N - k) * hk[static_cast<std::size_t>(d)][k] *
             hk[static_cast<std::size_t>(d)][k];
      energy(c, d) = s;
    }
  }
  Eigen::VectorXd l2 = energy.partialPivLu().solve(squares);
  clipped = false;
  for (Eigen::Index d = 0; d < n; ++d)
    if (!(l2[d] >= 0.0)) {
      l2[d] = 0.0;
      clipped = true;
    }
  return l2;
}

// K [sum_d lambda_d^2 W_d^T W_d] K^T.
Eigen::MatrixXd sandwich(const ResidualFilter& h, const Eigen::MatrixXd& z,
                         const Eigen::MatrixXd& gain, std::size_t N,
                         const Eigen::VectorXd& lambda2) {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(z.cols(), z.cols());
  const std::vector<Eigen::MatrixXd> w = reversed_through(h, z, N);
  for (std::size_t d = 0; d < w.size(); ++d)
    s += lambda2[static_cast<Eigen::Index>(d)] * (w[d].transpose() * w[d]);
  return gain * s * gain.transpose();
}

void require_finite(const std::vector<double>& v, const std::string& what) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k])) throw NonFiniteDataError(what, static_cast<long>(k), v[k]);
}

void validate_task(const MimoLoopModel& m, const MimoTaskData& t) {
  const std::size_t n = m.axes(), N = t.samples();
  const auto label = [&] { return fmt::format("task {}", t.task); };
  if (t.r.size() != n || t.y.size() != n || t.e.size() != n)
    throw LengthMismatchError(fmt::format("{}: {} axes of r, {} of y, {} of e for a {}-axis stage",
                                          label(), t.r.size(), t.y.size(), t.e.size(), n));
  if (N == 0) throw LengthMismatchError(label() + ": the task holds no samples");
  for (std::size_t a = 0; a < n; ++a) {
    if (t.r[a].size() != N || t.y[a].size() != N || t.e[a].size() != N)
      throw LengthMismatchError(
          fmt::format("{}, axis {}: signal lengths differ (r {}, y {}, e {}; "
                      "axis 0 has {})",
                      label(), a, t.r[a].size(), t.y[a].size(), t.e[a].size(), N));
    const std::string axis = fmt::format("{} axis {}", label(), a);
    require_finite(t.r[a], axis + " r");
    require_finite(t.y[a], axis + " y");
    require_finite(t.e[a], axis + " e");
  }
  if (static_cast<std::size_t>(t.theta.size()) != m.cff.size())
    throw LengthMismatchError(fmt::format("{}: theta has {} entries, the structure of Cff {}",
                                          label(), t.theta.size(), m.cff.size()));
  for (Eigen::Index i = 0; i < t.theta.size(); ++i)
    if (!std::isfinite(t.theta[i]))
      throw NonFiniteDataError(label() + " theta", static_cast<long>(i), t.theta[i]);
}

void validate_second(const Instrument& instrument, const MimoLoopModel& m, const MimoTaskData& t,
                     const MimoTaskData* second) {
  if (instrument.tasks < 2) return;
  if (!second)
    throw ConfigError(
        fmt::format("{} needs a second task run with the same theta", instrument.name));
  validate_task(m, *second);
  if (second->samples() != t.samples())
    throw LengthMismatchError(fmt::format("{}: task {} has {} samples, task {} has {}",
                                          instrument.name, t.task, t.samples(), second->task,
                                          second->samples()));
  if (second->theta != t.theta)
    throw ConfigError(fmt::format("{}: tasks {} and {} ran with different theta", instrument.name,
                                  t.task, second->task));
  if (second->r != t.r)
    throw ConfigError(fmt::format("{}: tasks {} and {} ran with different references",
                                  instrument.name, t.task, second->task));
}

// A light TaskData for the shared update steps (they read the id and theta only).
TaskData header_of(const MimoTaskData& t) {
  TaskData h;
  h.task = t.task;
  h.theta = t.theta;
  return h;
}

// L x_c of every channel, stacked.
Eigen::VectorXd stacked_prefiltered(const TransferFunction& prefilter, const Signals& x,
                                    std::size_t n, std::size_t N) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(n * N));
  for (std::size_t c = 0; c < n; ++c) {
    const Eigen::Map<const Eigen::VectorXd> x_c(x[c].data(), static_cast<Eigen::Index>(N));
    out.segment(static_cast<Eigen::Index>(c * N), static_cast<Eigen::Index>(N)) =
        prefiltered(prefilter, x_c);
  }
  return out;
}

// Every column of the reference's regressor must be excited.
void require_excited(const Eigen::VectorXd& rms, const std::vector<std::string>& names,
                     std::int64_t task) {
  for (Eigen::Index i = 0; i < rms.size(); ++i)
    if (!(rms[i] > 0.0))
      throw IllConditionedError(
          fmt::format("task {}: the reference does not excite basis function '{}'", task,
                      names[static_cast<std::size_t>(i)]),
          INFINITY);
}

// Each channel's sum of v^2.
Eigen::VectorXd channel_squares(const Eigen::VectorXd& v, std::size_t n, std::size_t N) {
  Eigen::VectorXd squares(static_cast<Eigen::Index>(n));
  for (std::size_t c = 0; c < n; ++c)
    squares[static_cast<Eigen::Index>(c)] =
        v.segment(static_cast<Eigen::Index>(c * N), static_cast<Eigen::Index>(N)).squaredNorm();
  return squares;
}

// Each channel's rms from its sum of squares.
std::vector<double> channel_rms(const Eigen::VectorXd& squares, std::size_t N) {
  std::vector<double> out;
  for (Eigen::Index c = 0; c < squares.size(); ++c)
    out.push_back(std::sqrt(squares[c] / static_cast<double>(N)));
  return out;
}

// Every axis's lambda^2 from the residual squares and the sandwich covariance into s.
Eigen::VectorXd multi_axis_covariance(const ResidualFilter& h, const Eigen::MatrixXd& z,
                                      std::size_t N, const Eigen::VectorXd& squares, IvSolution& s,
                                      Update& u) {
  bool clipped = false;
  const Eigen::VectorXd lambda2 = noise_levels(h, squares, N, clipped);
  s.covariance = sandwich(h, z, s.gain, N, lambda2);
  if (clipped)
    u.warnings.push_back(
        "the noise level of an axis came out negative from the residuals and "
        "was set to 0 (its share of the covariance is missing)");
  return lambda2;
}

bool sensitivity_colour(NoiseModel model) {
  return model == NoiseModel::kWhite || model == NoiseModel::kColoured;
}

// m1's instrument for rational entries, as one axis's (loop_dropped_instrument,
// rational_estimator.cpp): the loop dropped with the task's own F^j kept in the denominator
// columns, or Psi r for both parts where that is the better conditioned (at A^j = 1, F^j r is FIR
// in r and those columns fall into the numerator's span). Psi r alone left one axis's m1 76-261
// times opt's spread on the two-mass example (docs/rational.md).
Eigen::MatrixXd loop_dropped_columns(const MimoLoopModel& model, const Eigen::VectorXd& theta,
                                     const Signals& r, std::size_t N) {
  Eigen::MatrixXd psi_r = internal::rational_stacked_columns(
      model, nullptr, internal::reference_inputs(model, theta, r), N);
  Eigen::MatrixXd with_cff = internal::rational_stacked_columns(
      model, nullptr, internal::loop_dropped_inputs(model, theta, r), N);
  return internal::better_conditioned(std::move(with_cff), std::move(psi_r));
}

// The stacked relation with rational entries (mimo_rational_columns.hpp): the regressor's
// inputs filtered by each entry's 1 / A^j, the instruments carried over as for one axis
// (rational_estimator.hpp), two steps of refinement, and, where a rational entry shares its
// row, Newton's iteration on the row's bilinear relation (newton_moved) until it settles.
MimoUpdate rational_stacked_update(const MimoLoopModel& model, const EstimatorConfig& config,
                                   const MimoTaskData& task, const MimoTaskData* second) {
  const Instrument& instrument = ffrig::instrument(config.method);
  const Method method = config.method;
  const std::size_t n = model.axes(), N = task.samples();
  const std::vector<std::string> names = model.cff.names(model.axis_names);
  // Cff^j ran during the task: each entry's A must have been stable for the data to mean
  // anything.
  for (std::size_t e = 0; e < model.cff.entries().size(); ++e) {
    const CffEntry& entry = model.cff.entries()[e];
    if (!entry.basis.rational()) continue;
    const Polynomial a = entry.basis.denominator_polynomial(model.cff.entry_theta(task.theta, e));
    if (!schur_cohn_stable(a))
      throw UnstableFilterError(
          fmt::format("task {}: A(theta) of Cff entry {} <- {}", task.task,
                      model.axis_names.size() > entry.row ? model.axis_names[entry.row]
                                                          : std::to_string(entry.row),
                      model.axis_names.size() > entry.col ? model.axis_names[entry.col]
                                                          : std::to_string(entry.col)),
          TransferFunction(Polynomial({1.0}), a).max_pole_magnitude());
  }
  {
    require_excited(column_rms(internal::rational_stacked_columns(
                        model, nullptr, internal::reference_inputs(model, task.theta, task.r), N)),
                    names, task.task);
  }
  const internal::LoopInverse g(model, task.theta);
  const Eigen::VectorXd e = stacked_prefiltered(config.prefilter, task.e, n, N);
  const TaskData header = header_of(task);
  const TaskData second_header = second ? header_of(*second) : TaskData{};
  Signals y0;
  if (method == Method::kOptimal) y0 = noise_free_output(model, task.r, task.theta);
  Signals e0 = y0;
  for (std::size_t c = 0; c < y0.size(); ++c)
    for (std::size_t k = 0; k < N; ++k) e0[c][k] = task.r[c][k] - y0[c][k];

  const bool iterate = internal::rational_shares_row(model.cff);
  constexpr int kPasses = 30;
  Eigen::VectorXd step = Eigen::VectorXd::Zero(task.theta.size());
  Update u;
  Eigen::MatrixXd phi, z;
  IvSolution s;
  double change = INFINITY;
  Eigen::VectorXd e_pass = e;  // e plus Newton's constant of the pass (newton_moved)
  for (int pass = 0;; ++pass) {
    if (iterate) {
      e_pass =
          e + stacked_prefiltered(config.prefilter,
                                  internal::newton_moved(model, task.theta, task.y, step), n, N);
    }
    phi = prefiltered_channels(
        config.prefilter,
        internal::rational_regressor_columns(model, task.theta, task.y, task.e, step), n, N);
    u = internal::started_update(config, instrument, header, second ? &second_header : nullptr);
    u.samples = static_cast<long>(N);
    bool first = true;
    const auto instrument_at = [&](const Eigen::VectorXd& theta) {
      // A bootstrapped instrument starts from Psi r, as for one axis (rational_estimator.cpp).
      const bool start = first && instrument.bootstrapped;
      first = false;
      Eigen::MatrixXd zz;
      if (start) {
        zz = internal::rational_stacked_columns(
            model, nullptr, internal::reference_inputs(model, task.theta, task.r), N);
      } else if (method == Method::kLeastSquares) {
        zz = phi;
      } else if (method == Method::kMethod1) {
        zz = loop_dropped_columns(model, task.theta, task.r, N);
      } else if (method == Method::kMethod2) {
        zz = internal::rational_regressor_columns(model, task.theta, second->y, second->e, step);
      } else if (method == Method::kProposed) {
        const internal::LoopInverse g_b(model, theta);
        zz = internal::rational_stacked_columns(
            model, &g, internal::predicted_inputs(model, task.theta, theta, g_b, task.r), N);
      } else {
        zz = internal::rational_regressor_columns(model, task.theta, y0, e0, step);
      }
      return lagged_channels(zz, config.instrument_lags, n, N);
    };
    change = INFINITY;
    s = internal::bootstrapped_solve(instrument_at, phi, e_pass, config, instrument, names,
                                     task.theta, u, z, change);
    internal::refine_solution(s, z, phi, e_pass, 2);
    if (!iterate) break;
    // The largest move of a parameter relative to its value (theta's entries span 1e-8 .. 20).
    const Eigen::VectorXd next = task.theta + s.delta;
    double moved = 0.0;
    for (Eigen::Index i = 0; i < next.size(); ++i)
      moved = std::max(moved, std::abs(s.delta[i] - step[i]) / std::max(std::abs(next[i]), 1e-300));
    step = s.delta;
    // Newton converges quadratically: a pass that moved < 1e-8 leaves the next at the data's
    // rounding (~1e-11 here, measured), which 1e-13 never reaches.
    if (moved < 1e-8 || pass + 1 >= kPasses) break;
  }

  const Eigen::VectorXd rho = e_pass - phi * s.delta;
  MimoUpdate out;
  out.residual_rms = channel_rms(channel_squares(rho, n, N), N);
  // lambda^ from the residual projected off the regressor, as for one axis
  // (rational_estimator.cpp): m1's weak instrument leaves an update error phi (dtheta - delta)
  // in rho that would otherwise enter lambda^ (the 95 % intervals of x <- x covered 0.99).
  Eigen::Index rank = 0;
  const Eigen::VectorXd off = internal::off_regressor(phi, rho, rank);
  const auto rows = static_cast<double>(phi.rows());
  Eigen::VectorXd squares = channel_squares(off, n, N);
  squares *= static_cast<double>(rank) < rows ? rows / (rows - static_cast<double>(rank)) : 0.0;
  const bool coloured = sensitivity_colour(config.noise_model);
  const internal::LoopInverse gt(model, task.theta, true);
  ResidualFilter h{model, gt, config.prefilter, config.noise_filter, coloured, s.delta};
  h.rational_task = &task.theta;
  h.rational_next = task.theta + s.delta;
  const Eigen::VectorXd lambda2 = multi_axis_covariance(h, z, N, squares, s, u);
  for (Eigen::Index d = 0; d < lambda2.size(); ++d) out.lambda_hat.push_back(std::sqrt(lambda2[d]));
  u.lambda_hat = std::sqrt(lambda2.mean());
  finish_update(u, header, s, instrument, config, change);
  out.update = std::move(u);
  return out;
}

// Table I's analogue with rational entries: the noise-free regressor of the true stage (W exact
// with the other entries of a row at theta_limit), the noise-free instrument and the rational
// residual filter at theta_limit.
Eigen::MatrixXd rational_asymptotic_covariance(Method method, const MimoLoopModel& model,
                                               const Signals& r, const std::vector<double>& lambda,
                                               const TheoryPoint& at,
                                               const TheorySettings& settings, const Signals& y0,
                                               const internal::LoopInverse& g,
                                               const internal::LoopInverse& gt) {
  const std::size_t n = model.axes(), N = r[0].size();
  const Eigen::VectorXd& limit = at.theta_limit.size() ? at.theta_limit : at.theta_task;
  const Eigen::VectorXd step = limit - at.theta_task;
  Signals e0 = y0;
  for (std::size_t c = 0; c < n; ++c)
    for (std::size_t k = 0; k < N; ++k) e0[c][k] = r[c][k] - y0[c][k];
  const Eigen::MatrixXd noise_free =
      internal::rational_regressor_columns(model, at.theta_task, y0, e0, step);
  const Eigen::MatrixXd phi = prefiltered_channels(settings.prefilter, noise_free, n, N);
  Eigen::MatrixXd z;
  if (method == Method::kMethod1) {
    z = loop_dropped_columns(model, at.theta_task, r, N);
  } else if (method == Method::kProposed) {
    const Eigen::VectorXd& theta_b =
        at.theta_instrument.size() ? at.theta_instrument : at.theta_task;
    const internal::LoopInverse g_b(model, theta_b);
    z = internal::rational_stacked_columns(
        model, &g, internal::predicted_inputs(model, at.theta_task, theta_b, g_b, r), N);
  } else {
    z = noise_free;
  }
  z = lagged_channels(z, settings.instrument_lags, n, N);
  const Eigen::MatrixXd R = z.transpose() * phi;
  Eigen::MatrixXd w = settings.weighting;
  if (w.size() == 0) w = z.colwise().squaredNorm().cwiseInverse().asDiagonal();
  const Eigen::MatrixXd gain = internal::iv_gain(R, w);
  const bool coloured = sensitivity_colour(settings.noise);
  ResidualFilter h{model, gt, settings.prefilter, settings.h, coloured, step};
  h.rational_task = &at.theta_task;
  h.rational_next = limit;
  Eigen::VectorXd lambda2(static_cast<Eigen::Index>(n));
  for (std::size_t d = 0; d < n; ++d) lambda2[static_cast<Eigen::Index>(d)] = lambda[d] * lambda[d];
  if (settings.noise == NoiseModel::kNone) lambda2.setZero();
  return sandwich(h, z, gain, N, lambda2);
}

}  // namespace

LoopModel siso_loop_model(const MimoLoopModel& model) {
  if (model.axes() != 1) throw ConfigError("siso_loop_model: the stage has more than one axis");
  LoopModel m;
  m.feedback = model.feedback.at(0);
  m.basis = model.cff.entries().at(0).basis;
  if (model.true_plant) m.true_plant = model.true_plant->at(0);
  return m;
}

TaskData siso_task(const MimoTaskData& task) {
  if (task.axes() != 1) throw ConfigError("siso_task: the task has more than one axis");
  TaskData t;
  t.task = task.task;
  t.theta = task.theta;
  t.r = task.r[0];
  t.y = task.y[0];
  t.e = task.e[0];
  if (!task.u.empty()) t.u = task.u[0];
  return t;
}

MimoUpdate estimate_mimo_update(const MimoLoopModel& model, const EstimatorConfig& config,
                                const MimoTaskData& task, const MimoTaskData* second) {
  if (model.axes() != 1) return estimate_mimo_update_stacked(model, config, task, second);
  // One axis: the SISO estimator itself (its diagnostics, AR colour and rational basis too).
  const TaskData first = siso_task(task);
  TaskData other;
  if (second) other = siso_task(*second);
  MimoUpdate out;
  out.update = estimate_update(siso_loop_model(model), config, first, second ? &other : nullptr);
  out.lambda_hat = {out.update.lambda_hat};
  out.residual_rms = {out.update.residual_rms};
  return out;
}

MimoUpdate estimate_mimo_update_stacked(const MimoLoopModel& model, const EstimatorConfig& config,
                                        const MimoTaskData& task, const MimoTaskData* second) {
  const Instrument& instrument = ffrig::instrument(config.method);
  const Method method = config.method;
  if (!(method == Method::kLeastSquares || method == Method::kMethod1 ||
        method == Method::kMethod2 || method == Method::kProposed || method == Method::kOptimal))
    throw ConfigError(
        fmt::format("instrument '{}' is not defined for a multi-axis stage (ls, m1, "
                    "m2, prop and opt are)",
                    instrument.name));
  if (config.instrument_lags < 0) throw ConfigError("instrument_lags must be >= 0");
  validate_task(model, task);
  validate_second(instrument, model, task, second);
  if (model.cff.rational()) return rational_stacked_update(model, config, task, second);
  const std::size_t n = model.axes(), N = task.samples();
  const std::vector<std::string> names = model.cff.names(model.axis_names);
  // The reference must excite every function of every entry.
  { require_excited(column_rms(stacked_columns(model, nullptr, task.r)), names, task.task); }

  // The regressor psi_i G_ca y_b and the error of every channel, both through L.
  const internal::LoopInverse g(model, task.theta);
  const Eigen::MatrixXd phi =
      prefiltered_channels(config.prefilter, stacked_columns(model, &g, task.y), n, N);
  const Eigen::VectorXd e = stacked_prefiltered(config.prefilter, task.e, n, N);

  const TaskData header = header_of(task);
  const TaskData second_header = second ? header_of(*second) : TaskData{};
  Update u =
      internal::started_update(config, instrument, header, second ? &second_header : nullptr);
  u.samples = static_cast<long>(N);

  Signals y0;
  if (method == Method::kOptimal) y0 = noise_free_output(model, task.r, task.theta);
  const auto instrument_at = [&](const Eigen::VectorXd& theta) {
    Eigen::MatrixXd z;
    if (method == Method::kLeastSquares) {
      z = phi;
    } else if (method == Method::kMethod1) {
      z = stacked_columns(model, nullptr, task.r);
    } else if (method == Method::kMethod2) {
      z = stacked_columns(model, &g, second->y);
    } else if (method == Method::kProposed) {
      const internal::LoopInverse g_b(model, theta);
      z = stacked_columns(model, &g, predicted_output(model, g_b, theta - task.theta, task.r));
    } else {
      z = stacked_columns(model, &g, y0);
    }
    return lagged_channels(z, config.instrument_lags, n, N);
  };
  Eigen::MatrixXd z;
  double change = INFINITY;
  IvSolution s = internal::bootstrapped_solve(instrument_at, phi, e, config, instrument, names,
                                              task.theta, u, z, change);

  // The residual of every channel and the covariance for the coloured residual h eps.
  const Eigen::VectorXd rho = e - phi * s.delta;
  MimoUpdate out;
  const Eigen::VectorXd squares = channel_squares(rho, n, N);
  out.residual_rms = channel_rms(squares, N);
  const bool coloured = sensitivity_colour(config.noise_model);
  const internal::LoopInverse gt(model, task.theta, true);
  const ResidualFilter h{model,
                         gt,
                         config.prefilter,
                         config.noise_filter,
                         coloured,
                         coloured ? Eigen::VectorXd(task.theta + s.delta) : s.delta};
  Eigen::VectorXd lambda2;
  if (n == 1) {
    // One axis: the SISO sandwich itself (estimator.cpp), on the same residual squares.
    double l2 = 0.0;
    s.covariance =
        sandwich_covariance(s.gain, reversed_through(h, z, N)[0], impulses_from(h, 0, N)[0],
                            s.residual_rms * s.residual_rms * static_cast<double>(N), &l2);
    lambda2 = Eigen::VectorXd::Constant(1, l2);
  } else {
    lambda2 = multi_axis_covariance(h, z, N, squares, s, u);
  }
  for (Eigen::Index d = 0; d < lambda2.size(); ++d) out.lambda_hat.push_back(std::sqrt(lambda2[d]));
  u.lambda_hat = std::sqrt(lambda2.mean());
  finish_update(u, header, s, instrument, config, change);
  out.update = std::move(u);
  return out;
}

std::optional<Eigen::MatrixXd> mimo_asymptotic_covariance(Method method, const MimoLoopModel& model,
                                                          const Signals& r,
                                                          const std::vector<double>& lambda,
                                                          const TheoryPoint& at,
                                                          const TheorySettings& settings) {
  if (!(method == Method::kMethod1 || method == Method::kProposed || method == Method::kOptimal))
    return std::nullopt;
  const std::size_t n = model.axes();
  if (r.size() != n || lambda.size() != n)
    throw ConfigError(
        fmt::format("{} references and {} noise levels for {} axes", r.size(), lambda.size(), n));
  const std::size_t N = r[0].size();
  const Signals y0 = noise_free_output(model, r, at.theta_task);
  const internal::LoopInverse g(model, at.theta_task), gt(model, at.theta_task, true);
  if (model.cff.rational())
    return rational_asymptotic_covariance(method, model, r, lambda, at, settings, y0, g, gt);
  const Eigen::MatrixXd phi =
      prefiltered_channels(settings.prefilter, stacked_columns(model, &g, y0), n, N);
  Eigen::MatrixXd z;
  if (method == Method::kMethod1) {
    z = stacked_columns(model, nullptr, r);
  } else if (method == Method::kProposed) {
    const Eigen::VectorXd& theta_b =
        at.theta_instrument.size() ? at.theta_instrument : at.theta_task;
    z = stacked_columns(
        model, &g,
        predicted_output(model, internal::LoopInverse(model, theta_b), theta_b - at.theta_task, r));
  } else {
    z = stacked_columns(model, &g, y0);
  }
  z = lagged_channels(z, settings.instrument_lags, n, N);
  // The gain of (4): K = (R^T W R)^-1 R^T W, R = sum z^T phi; an empty W is the identity on
  // the columns scaled to unit RMS (the estimator's), i.e. diag(1 / sum z_i^2) here.
  const Eigen::MatrixXd R = z.transpose() * phi;
  Eigen::MatrixXd w = settings.weighting;
  if (w.size() == 0) w = z.colwise().squaredNorm().cwiseInverse().asDiagonal();
  const Eigen::MatrixXd gain = internal::iv_gain(R, w);
  const Eigen::VectorXd& limit = at.theta_limit.size() ? at.theta_limit : at.theta_task;
  const bool coloured = sensitivity_colour(settings.noise);
  const ResidualFilter h{
      model,      gt,       settings.prefilter,
      settings.h, coloured, coloured ? limit : Eigen::VectorXd(limit - at.theta_task)};
  Eigen::VectorXd lambda2(static_cast<Eigen::Index>(n));
  for (std::size_t d = 0; d < n; ++d) lambda2[static_cast<Eigen::Index>(d)] = lambda[d] * lambda[d];
  if (settings.noise == NoiseModel::kNone) lambda2.setZero();
  return sandwich(h, z, gain, N, lambda2);
}

}  // namespace ffrig
