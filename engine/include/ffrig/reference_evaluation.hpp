// Task flexibility: what a feedforward learned on one reference does on another. A task on
// reference B is run with theta (or an ILC's learned signal f) frozen, on the same plant, Cfb,
// noise and task length as the training reference A, and its error is measured twice: with the
// task's noise, and noise-free (the reference-induced part e_r, what feedforward can remove).
// Pure math over the loop objects (by superposition, SuperposedLoop); no I/O.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ffrig/reference.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/superposed_loop.hpp"

namespace ffrig {

/// Root mean square and largest |.| of a signal [its unit].
struct SignalSize {
  double rms = 0.0, max_abs = 0.0;
};
SignalSize signal_size(const double* x, std::size_t n);

/// The error of one frozen task [m]: with the task's noise, and its reference-induced part.
struct FrozenTaskError {
  SignalSize with_noise;
  SignalSize reference_induced;
};

/// The rig of `config` driven by `reference` instead of config.reference (everything else,
/// N included, is config's). Not thread-safe (its loop keeps scratch): one per worker.
class ReferenceEvaluator {
 public:
  /// @throws ConfigError if the reference does not fit in config.samples or the config is
  /// invalid.
  ReferenceEvaluator(const RigConfig& config, const ReferenceConfig& reference);
  ~ReferenceEvaluator();

  /// A task with Cff(theta) frozen; its noise is that of (config.seed, realization, task).
  FrozenTaskError evaluate(const Eigen::VectorXd& theta, std::uint64_t realization,
                           std::int64_t task);
  /// The same task's measured error e (with noise), N samples [m], for learners that need it.
  void task_error(const Eigen::VectorXd& theta, std::uint64_t realization, std::int64_t task,
                  std::vector<double>& e);
  /// A task with a free feedforward signal f [N] (N samples) added to the plant input, e.g. an
  /// ILC's: e = e_unforced - S P f, S P by the true plant's transfer functions.
  /// @throws LengthMismatchError if f has not N samples.
  FrozenTaskError evaluate_signal(const Eigen::VectorXd& f, std::uint64_t realization,
                                  std::int64_t task);

  /// r(k) of this reference, k = 0..N-1 [m].
  const std::vector<double>& reference() const { return noisy_->reference(); }
  /// e without feedforward, noise-free (S r) [m].
  const std::vector<double>& free_error() const { return free_error_; }
  /// e without feedforward with the noise of (realization, task) [m].
  void unforced_error(std::uint64_t realization, std::int64_t task, std::vector<double>& out) {
    noisy_->unforced_error(realization, task, out);
  }
  /// S P f for the true plant (f and the result: N samples).
  std::vector<double> process_sensitivity_times(const Eigen::VectorXd& f) const;
  const RigConfig& config() const { return config_; }

 private:
  RigConfig config_;
  std::unique_ptr<SuperposedLoop> noisy_;
  std::unique_ptr<SuperposedLoop> quiet_;
  std::vector<double> free_error_;
  TransferFunction sp_;  // S P of the true plant
  std::vector<double> scratch_;
  TaskData task_;
};

}  // namespace ffrig
