// One task of every axis of a multi-axis stage at once, in-process (core, no I/O): the MIMO
// controller u = Cff(theta) r + Cfb e (a MimoAxisController per axis) and the coupled stage
// y = P u + v (MimoPlant), stepped sample by sample in the order the rig runs them (every u_a(k)
// first, then every y_c(k)). The rig runs the same two pieces in its processes. All filters are
// built in the constructor; a sample allocates nothing (begin_task only sets coefficients).
// With one axis the loop is the SISO controller and PlantEmulator, bit for bit (the same
// filters in the same order; axis 0's noise is the SISO stream).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ffrig/mimo_axis_controller.hpp"
#include "ffrig/mimo_loop_types.hpp"
#include "ffrig/mimo_plant.hpp"
#include "ffrig/mimo_stage.hpp"

namespace ffrig {

class MimoLoop {
 public:
  /// @param plant P, n x n row-major (causal entries; zero entries cost nothing)
  /// @param model Cfb (strictly proper entries) and the structure of Cff
  /// @param reference r_a(k) of every axis, the same length
  /// @param extended P in long double for MimoPlant (exact_stage_extended), or empty
  /// @throws ConfigError for mismatched sizes, a Cfb entry that is not strictly proper, a bad
  ///         lambda; UnstableFilterError for an unstable H.
  MimoLoop(const std::vector<TransferFunction>& plant, const MimoLoopModel& model,
           const MimoNoise& noise, std::vector<std::vector<double>> reference, std::uint64_t seed,
           const ExtendedStage& extended = {});

  std::size_t axes() const { return n_; }
  std::size_t samples() const { return reference_[0].size(); }
  /// Runs task `task` of `realization` with Cff(theta) and fills `out` (its buffers reused).
  /// @throws LengthMismatchError for a theta of the wrong size.
  void run_task(const Eigen::VectorXd& theta, std::int64_t task, std::uint64_t realization,
                MimoTaskData& out);

 private:
  std::size_t n_;
  CffStructure cff_;
  std::vector<std::vector<double>> reference_;
  std::vector<MimoAxisController> controllers_;
  MimoPlant plant_;
  std::vector<Eigen::VectorXd> row_theta_;  // one per axis, sized once
  std::vector<double> u_, y_, e_;           // per-sample scratch, sized once
};

}  // namespace ffrig
