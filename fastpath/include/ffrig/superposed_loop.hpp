// The closed loop of a task by superposition, for Monte Carlo engines. The loop is linear and
// Cff(theta) = sum_i psi_i theta_i acts on the reference only, so the servo error splits into
//   e(theta) = e_r(0) - sum_i theta_i (S P psi_i r) + e_v,
// a reference part affine in theta and the noise part e_v: the loop's response to the noise
// alone (r = 0), which does not depend on theta. The reference parts are computed once, by the
// controller and plant objects the rig runs (noise off); e_v once per (realization, task) and
// shared by every method of a study. A task then costs N (n_theta + 1) multiply-adds instead of
// a sample-by-sample loop, and gives run_task's numbers up to rounding (~1e-16 of the signals).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "ffrig/error_stats.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

class FeedbackFeedforwardController;
class PlantEmulator;

class SuperposedLoop {
 public:
  /// @throws ConfigError for an invalid config.
  explicit SuperposedLoop(const RigConfig& config);
  ~SuperposedLoop();
  SuperposedLoop(const SuperposedLoop&) = delete;
  SuperposedLoop& operator=(const SuperposedLoop&) = delete;

  /// e_v of task `task` of `realization`: the noise the plant emulator draws for that task
  /// (stream_seed(seed, realization, task)) through the closed loop with r = 0. With S H = 1
  /// (the paper's noise model) it is -eps exactly (docs/paper-setup.md: e = e_r - eps); for white
  /// or coloured v the loop objects run with a zero reference. Not thread-safe: one per worker.
  void noise_response(std::uint64_t realization, std::int64_t task, std::vector<double>& out);

  /// e of task `task` of `realization` without feedforward (Cff = 0): e_r(0) + e_v, what
  /// fill_task starts from. Computed once per task and shared by every theta (every method).
  void unforced_error(std::uint64_t realization, std::int64_t task, std::vector<double>& out);

  /// What fill_task learnt of the data while writing them, so that no later pass re-reads
  /// them for it: whether every sample of r, y and e is finite, and (when they are) e's
  /// error_stats_fast, the same bits.
  struct Filled {
    bool finite = false;
    ErrorStats error;
  };

  /// The data of task `task` run with Cff(theta), from its unforced_error():
  /// e = e_unforced - sum_i theta_i S P psi_i r and y = r - e. u is left empty: no estimator
  /// reads it. r_in_place: out.r already holds reference() (the caller filled this buffer from
  /// this loop before, see id()), so it is neither compared nor copied.
  /// @throws LengthMismatchError if theta or the unforced error does not fit.
  Filled fill_task(const Eigen::VectorXd& theta, std::int64_t task,
                   const std::vector<double>& unforced, TaskData& out,
                   bool r_in_place = false) const;

  /// Distinct for every loop of the process (never 0): a buffer filled by the loop with this id
  /// holds its reference(), which never changes.
  std::uint64_t id() const { return id_; }
  std::size_t samples() const { return reference_.size(); }
  const std::vector<double>& reference() const { return reference_; }

 private:
  std::uint64_t id_;
  std::vector<double> reference_;
  bool reference_finite_ = false;
  std::vector<double> free_error_;  // e_r(0) = S r: feedback alone, no feedforward
  std::size_t basis_size_ = 0;
  // Column i (N samples) of gain_ = S P psi_i r = e_r(0) - e_r(unit_i).
  std::vector<double> gain_;
  NoiseModel noise_model_;
  double lambda_;
  std::uint64_t seed_;
  // For white and coloured v: the loop objects with r = 0 that produce e_v.
  std::unique_ptr<FeedbackFeedforwardController> quiet_controller_;
  std::unique_ptr<PlantEmulator> noisy_plant_;
};

}  // namespace ffrig
