#include "ffrig/mimo_plant.hpp"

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

MimoPlant::MimoPlant(const std::vector<TransferFunction>& plant,
                     const std::vector<TransferFunction>& feedback, const MimoNoise& noise,
                     std::uint64_t seed, const ExtendedStage& extended)
    : n_(noise.lambda.size()), noise_model_(noise.model), lambda_(noise.lambda), seed_(seed) {
  const std::size_t n = n_;
  if (n == 0) throw ConfigError("a multi-axis stage needs a noise level per axis (none given)");
  if (plant.size() != n * n || feedback.size() != n * n)
    throw ConfigError(
        fmt::format("a {}-axis stage needs {} entries of P and of Cfb (P has {}, "
                    "Cfb {})",
                    n, n * n, plant.size(), feedback.size()));
  for (std::size_t a = 0; a < n; ++a)
    if (!(lambda_[a] >= 0.0) || !std::isfinite(lambda_[a]))
      throw ConfigError(fmt::format("noise lambda of axis {} must be a finite number >= 0", a));
  if (!extended.empty() && extended.size() != n * n)
    throw ConfigError(fmt::format("a {}-axis stage needs {} entries of its extended P (it has {})",
                                  n, n * n, extended.size()));
  if (noise.model == NoiseModel::kColoured && !noise.h.is_stable())
    throw UnstableFilterError("H (coloured noise model)", noise.h.max_pole_magnitude());
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const TransferFunction& p = plant[a * n + b];
      if (!extended.empty()) {
        if (extended[a * n + b])
          plant_.push_back({a, b, Filter(TransferFunction()), Filter(TransferFunction()), true,
                            extended[a * n + b]->recursion});
      } else if (!is_zero(p)) {
        const PlantRealization real = realize_with_integrators(p);
        plant_.push_back({a, b, Filter(real.rest), Filter(integrators_of(real.integrators)), false,
                          DeltaRecursion()});
      }
      const TransferFunction& c = feedback[a * n + b];
      if (!is_zero(c) && noise.model == NoiseModel::kInverseSensitivity)
        noise_feedback_.push_back({a, b, Filter(c)});
    }
  if (noise.model == NoiseModel::kColoured)
    for (std::size_t a = 0; a < n; ++a) noise_colour_.emplace_back(noise.h);
  gauss_.resize(n);
  w_.assign(n, 0.0);
  eps_.assign(n, 0.0);
}

void MimoPlant::begin_task(std::uint64_t task, std::uint64_t realization) {
  for (Path& p : noise_feedback_) p.filter.reset();
  for (PlantPath& p : plant_) {
    p.rest.reset();
    p.integrators.reset();
    p.extended_plant.reset();
  }
  for (Filter& f : noise_colour_) f.reset();
  for (std::size_t a = 0; a < n_; ++a)
    gauss_[a].reseed(axis_stream_seed(seed_, a, realization, task));
}

void MimoPlant::step(const double* u, double* y) {
  const std::size_t n = n_;
  for (std::size_t a = 0; a < n; ++a) {
    eps_[a] = noise_model_ == NoiseModel::kNone ? 0.0 : lambda_[a] * gauss_[a].next();
    w_[a] = 0.0;
    y[a] = 0.0;
  }
  // v = (I + P Cfb) eps added to P u equals P (u + Cfb eps) + eps (PlantEmulator's form).
  for (Path& p : noise_feedback_) w_[p.row] += p.filter.step(eps_[p.col]);
  for (std::size_t a = 0; a < n; ++a) w_[a] = noise_feedback_.empty() ? u[a] : u[a] + w_[a];
  for (PlantPath& p : plant_)
    y[p.row] += p.extended ? static_cast<double>(p.extended_plant.step(w_[p.col]))
                           : p.integrators.step(p.rest.step(w_[p.col]));
  for (std::size_t c = 0; c < n; ++c) {
    switch (noise_model_) {
      case NoiseModel::kNone:
        break;
      case NoiseModel::kInverseSensitivity:
      case NoiseModel::kWhite:
        y[c] += eps_[c];
        break;
      case NoiseModel::kColoured:
        y[c] += noise_colour_[c].step(eps_[c]);
        break;
    }
  }
}

}  // namespace ffrig
