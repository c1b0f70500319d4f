#include "ffrig/mimo_loop.hpp"

#include <fmt/format.h>

#include "ffrig/errors.hpp"

namespace ffrig {
namespace {

// The sizes MimoLoop checks before its pieces are built (their messages name the axis counts).
const MimoLoopModel& checked(const MimoLoopModel& model, const std::vector<TransferFunction>& plant,
                             const MimoNoise& noise,
                             const std::vector<std::vector<double>>& reference) {
  const std::size_t n = model.axes();
  if (plant.size() != n * n || model.feedback.size() != n * n)
    throw ConfigError(
        fmt::format("a {}-axis stage needs {} entries of P and of Cfb (P has {}, "
                    "Cfb {})",
                    n, n * n, plant.size(), model.feedback.size()));
  if (reference.size() != n)
    throw ConfigError(fmt::format("{} references for {} axes", reference.size(), n));
  if (noise.lambda.size() != n)
    throw ConfigError(fmt::format("{} noise levels for {} axes", noise.lambda.size(), n));
  return model;
}

}  // namespace

MimoLoop::MimoLoop(const std::vector<TransferFunction>& plant, const MimoLoopModel& model,
                   const MimoNoise& noise, std::vector<std::vector<double>> reference,
                   std::uint64_t seed, const ExtendedStage& extended)
    : n_(checked(model, plant, noise, reference).axes()),
      cff_(model.cff),
      reference_(std::move(reference)),
      plant_(plant, model.feedback, noise, seed, extended) {
  controllers_.reserve(n_);
  for (std::size_t a = 0; a < n_; ++a) {
    controllers_.emplace_back(model, a, reference_);
    row_theta_.emplace_back(
        Eigen::VectorXd::Zero(static_cast<Eigen::Index>(controllers_.back().size())));
  }
  for (auto* v : {&u_, &y_, &e_}) v->assign(n_, 0.0);
}

void MimoLoop::run_task(const Eigen::VectorXd& theta, std::int64_t task, std::uint64_t realization,
                        MimoTaskData& out) {
  if (static_cast<std::size_t>(theta.size()) != cff_.size())
    throw LengthMismatchError(
        fmt::format("theta has {} entries, the structure of Cff {}", theta.size(), cff_.size()));
  for (std::size_t a = 0; a < n_; ++a) {
    controllers_[a].row_theta_into(theta, row_theta_[a]);
    controllers_[a].begin_task(row_theta_[a]);
  }
  plant_.begin_task(static_cast<std::uint64_t>(task), realization);
  const std::size_t n = n_, N = samples();
  out.task = task;
  out.theta = theta;
  for (auto* v : {&out.r, &out.u, &out.y, &out.e}) {
    v->resize(n);
    for (auto& s : *v) s.resize(N);
  }
  for (std::size_t k = 0; k < N; ++k) {
    for (std::size_t a = 0; a < n; ++a) u_[a] = controllers_[a].control();
    plant_.step(u_.data(), y_.data());
    for (std::size_t c = 0; c < n; ++c) {
      e_[c] = reference_[c][k] - y_[c];
      out.r[c][k] = reference_[c][k];
      out.u[c][k] = u_[c];
      out.y[c][k] = y_[c];
      out.e[c][k] = e_[c];
    }
    for (std::size_t a = 0; a < n; ++a) controllers_[a].close(e_.data(), y_[a]);
  }
}

}  // namespace ffrig
