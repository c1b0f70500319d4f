#include "ffrig/reference_evaluation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/ilc.hpp"

namespace ffrig {

SignalSize signal_size(const double* x, std::size_t n) {
  SignalSize s;
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    sum += x[k] * x[k];
    s.max_abs = std::max(s.max_abs, std::abs(x[k]));
  }
  s.rms = n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  return s;
}

namespace {

RigConfig with_reference(RigConfig config, const ReferenceConfig& reference) {
  config.reference = reference;
  return config;
}

RigConfig noise_free(RigConfig config) {
  config.noise.model = NoiseModel::kNone;
  return config;
}

}  // namespace

ReferenceEvaluator::ReferenceEvaluator(const RigConfig& config, const ReferenceConfig& reference)
    : config_(with_reference(config, reference)),
      noisy_(std::make_unique<SuperposedLoop>(config_)),
      quiet_(std::make_unique<SuperposedLoop>(noise_free(config_))),
      sp_(process_sensitivity(true_plant(config_), config_.feedback)) {
  quiet_->unforced_error(0, 0, free_error_);
}

ReferenceEvaluator::~ReferenceEvaluator() = default;

FrozenTaskError ReferenceEvaluator::evaluate(const Eigen::VectorXd& theta,
                                             std::uint64_t realization, std::int64_t task) {
  FrozenTaskError out;
  quiet_->fill_task(theta, task, free_error_, task_);
  out.reference_induced = signal_size(task_.e.data(), task_.e.size());
  noisy_->unforced_error(realization, task, scratch_);
  noisy_->fill_task(theta, task, scratch_, task_);
  out.with_noise = signal_size(task_.e.data(), task_.e.size());
  return out;
}

void ReferenceEvaluator::task_error(const Eigen::VectorXd& theta, std::uint64_t realization,
                                    std::int64_t task, std::vector<double>& e) {
  noisy_->unforced_error(realization, task, scratch_);
  noisy_->fill_task(theta, task, scratch_, task_);
  e = task_.e;
}

std::vector<double> ReferenceEvaluator::process_sensitivity_times(const Eigen::VectorXd& f) const {
  if (static_cast<std::size_t>(f.size()) != free_error_.size())
    throw LengthMismatchError(
        fmt::format("reference evaluation: the feedforward signal has {} samples, the task {}",
                    f.size(), free_error_.size()));
  const std::vector<double> x(f.data(), f.data() + f.size());
  // Extended precision: S P has the closed loop's poles near z = 1 (as ilc.hpp's models do).
  return filter_signal_extended(sp_, x);
}

FrozenTaskError ReferenceEvaluator::evaluate_signal(const Eigen::VectorXd& f,
                                                    std::uint64_t realization, std::int64_t task) {
  const std::vector<double> spf = process_sensitivity_times(f);
  const std::size_t n = spf.size();
  FrozenTaskError out;
  scratch_.resize(n);
  for (std::size_t k = 0; k < n; ++k) scratch_[k] = free_error_[k] - spf[k];
  out.reference_induced = signal_size(scratch_.data(), n);
  noisy_->unforced_error(realization, task, scratch_);
  for (std::size_t k = 0; k < n; ++k) scratch_[k] -= spf[k];
  out.with_noise = signal_size(scratch_.data(), n);
  return out;
}

}  // namespace ffrig
