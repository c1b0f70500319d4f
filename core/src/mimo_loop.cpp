#include "ffrig/mimo_loop.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ffrig/errors.hpp"

namespace ffrig {
namespace {

TransferFunction integrators_of(int m) {
  Polynomial unit({1.0});
  for (int i = 0; i < m; ++i) unit = unit * Polynomial({1.0, -1.0});
  return TransferFunction(Polynomial({1.0}), unit);
}

// A tag that keeps the other axes' streams apart from axis 0's (the SISO stream).
constexpr std::uint64_t kAxisStreamTag = 0x6d696d6f2d617869ULL;  // "mimo-axi"

}  // namespace

std::uint64_t axis_stream_seed(std::uint64_t seed, std::size_t axis, std::uint64_t realization,
                               std::uint64_t task) {
  if (axis == 0) return stream_seed(seed, realization, task);
  return stream_seed(stream_seed(seed ^ kAxisStreamTag, axis, 0), realization, task);
}

MimoLoop::MimoLoop(const std::vector<TransferFunction>& plant, const MimoLoopModel& model,
                   const MimoNoise& noise, std::vector<std::vector<double>> reference,
                   std::uint64_t seed)
    : n_(model.axes()),
      cff_(model.cff),
      reference_(std::move(reference)),
      noise_model_(noise.model),
      lambda_(noise.lambda),
      seed_(seed) {
  const std::size_t n = n_;
  if (plant.size() != n * n || model.feedback.size() != n * n)
    throw ConfigError(
        fmt::format("a {}-axis stage needs {} entries of P and of Cfb (P has {}, "
                    "Cfb {})",
                    n, n * n, plant.size(), model.feedback.size()));
  if (reference_.size() != n)
    throw ConfigError(fmt::format("{} references for {} axes", reference_.size(), n));
  for (std::size_t a = 0; a < n; ++a)
    if (reference_[a].empty() || reference_[a].size() != reference_[0].size())
      throw ConfigError(fmt::format("the reference of axis {} has {} samples, axis 0 {}", a,
                                    reference_[a].size(), reference_[0].size()));
  if (lambda_.size() != n)
    throw ConfigError(fmt::format("{} noise levels for {} axes", lambda_.size(), n));
  for (std::size_t a = 0; a < n; ++a)
    if (!(lambda_[a] >= 0.0) || !std::isfinite(lambda_[a]))
      throw ConfigError(fmt::format("noise lambda of axis {} must be a finite number >= 0", a));
  if (noise.model == NoiseModel::kColoured && !noise.h.is_stable())
    throw UnstableFilterError("H (coloured noise model)", noise.h.max_pole_magnitude());
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const TransferFunction& p = plant[a * n + b];
      if (!is_zero(p)) {
        const PlantRealization real = realize_with_integrators(p);
        plant_.push_back({a, b, Filter(real.rest), Filter(integrators_of(real.integrators))});
      }
      const TransferFunction& c = model.feedback[a * n + b];
      if (is_zero(c)) continue;
      if (!c.strictly_proper())
        throw ConfigError(
            fmt::format("Cfb entry ({}, {}) must be strictly proper (numerator {} "
                        "must start with 0): u(k) is sent before y(k) is measured",
                        a, b, describe(c.num())));
      feedback_.push_back({a, b, Filter(c)});
      if (noise.model == NoiseModel::kInverseSensitivity)
        noise_feedback_.push_back({a, b, Filter(c)});
    }
  std::size_t longest = 1;
  for (const CffEntry& e : cff_.entries()) {
    feedforward_.push_back(
        {e.row, e.col,
         Filter(e.basis.cff(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(e.basis.size()))))});
    longest = std::max(longest, e.basis.max_length());
    entry_theta_.emplace_back(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(e.basis.size())));
  }
  if (noise.model == NoiseModel::kColoured)
    for (std::size_t a = 0; a < n; ++a) noise_colour_.emplace_back(noise.h);
  gauss_.resize(n);
  for (auto* v : {&u_ff_, &u_fb_, &u_, &w_, &eps_, &y_, &e_}) v->assign(n, 0.0);
  coefficients_.assign(longest, 0.0);
}

void MimoLoop::begin_task(const Eigen::VectorXd& theta, std::uint64_t task,
                          std::uint64_t realization) {
  if (static_cast<std::size_t>(theta.size()) != cff_.size())
    throw LengthMismatchError(
        fmt::format("theta has {} entries, the structure of Cff {}", theta.size(), cff_.size()));
  for (std::size_t e = 0; e < feedforward_.size(); ++e) {
    const Basis& basis = cff_.entries()[e].basis;
    entry_theta_[e] = theta.segment(static_cast<Eigen::Index>(cff_.offset(e)),
                                    static_cast<Eigen::Index>(basis.size()));
    basis.feedforward_into(entry_theta_[e], coefficients_);
    feedforward_[e].filter.set_fir_numerator(coefficients_);
    feedforward_[e].filter.reset();
  }
  for (auto* paths : {&feedback_, &noise_feedback_})
    for (Path& p : *paths) p.filter.reset();
  for (PlantPath& p : plant_) {
    p.rest.reset();
    p.integrators.reset();
  }
  for (Filter& f : noise_colour_) f.reset();
  for (std::size_t a = 0; a < n_; ++a)
    gauss_[a].reseed(axis_stream_seed(seed_, a, realization, task));
}

void MimoLoop::run_task(const Eigen::VectorXd& theta, std::int64_t task, std::uint64_t realization,
                        MimoTaskData& out) {
  begin_task(theta, static_cast<std::uint64_t>(task), realization);
  const std::size_t n = n_, N = samples();
  out.task = task;
  out.theta = theta;
  for (auto* v : {&out.r, &out.u, &out.y, &out.e}) {
    v->resize(n);
    for (auto& s : *v) s.resize(N);
  }
  for (std::size_t k = 0; k < N; ++k) {
    // u(k) = Cff r(k) + Cfb e (Cfb strictly proper: its output does not need e(k)).
    for (std::size_t a = 0; a < n; ++a) u_ff_[a] = u_fb_[a] = 0.0;
    for (Path& p : feedforward_) u_ff_[p.row] += p.filter.step(reference_[p.col][k]);
    for (Path& p : feedback_) u_fb_[p.row] += p.filter.peek();
    for (std::size_t a = 0; a < n; ++a) {
      u_[a] = u_ff_[a] + u_fb_[a];
      eps_[a] = noise_model_ == NoiseModel::kNone ? 0.0 : lambda_[a] * gauss_[a].next();
      w_[a] = 0.0;
      y_[a] = 0.0;
    }
    // v = (I + P Cfb) eps added to P u equals P (u + Cfb eps) + eps (PlantEmulator's form).
    for (Path& p : noise_feedback_) w_[p.row] += p.filter.step(eps_[p.col]);
    for (std::size_t a = 0; a < n; ++a) w_[a] = noise_feedback_.empty() ? u_[a] : u_[a] + w_[a];
    for (PlantPath& p : plant_) y_[p.row] += p.integrators.step(p.rest.step(w_[p.col]));
    for (std::size_t c = 0; c < n; ++c) {
      switch (noise_model_) {
        case NoiseModel::kNone:
          break;
        case NoiseModel::kInverseSensitivity:
        case NoiseModel::kWhite:
          y_[c] += eps_[c];
          break;
        case NoiseModel::kColoured:
          y_[c] += noise_colour_[c].step(eps_[c]);
          break;
      }
      e_[c] = reference_[c][k] - y_[c];
      out.r[c][k] = reference_[c][k];
      out.u[c][k] = u_[c];
      out.y[c][k] = y_[c];
      out.e[c][k] = e_[c];
    }
    for (Path& p : feedback_) p.filter.step(e_[p.col]);
  }
}

}  // namespace ffrig
