// One task of every axis of a multi-axis stage at once, in-process (core, no I/O): the MIMO
// controller u = Cff(theta) r + Cfb e and the coupled stage y = P u + v, stepped sample by
// sample in the order the rig runs them (every u_a(k) first, then every y_c(k)). All filters are
// built in the constructor; a sample allocates nothing (begin_task only sets coefficients).
// With one axis the loop is the SISO controller and PlantEmulator, bit for bit (the same
// filters in the same order; axis 0's noise is the SISO stream).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ffrig/filter.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/random.hpp"

namespace ffrig {

/// The measured data of one task of every axis (index [axis][k]).
struct MimoTaskData {
  std::int64_t task = 0;
  Eigen::VectorXd theta;  ///< the stacked theta^j Cff ran with
  std::vector<std::vector<double>> r, u, y, e;
  std::size_t axes() const { return r.size(); }
  std::size_t samples() const { return r.empty() ? 0 : r[0].size(); }
};

/// The disturbance of every axis: v = (I + P Cfb) eps (S H = I), v = eps, or v_c = H eps_c;
/// eps_c white with standard deviation lambda[c], independent between axes.
struct MimoNoise {
  NoiseModel model = NoiseModel::kInverseSensitivity;
  std::vector<double> lambda;  ///< [m] per axis
  TransferFunction h;          ///< H for kColoured (the same for every axis)
};

/// The seed of axis c's noise stream: axis 0 is the SISO stream stream_seed(seed, realization,
/// task), so that a one-axis stage draws the SISO noise.
std::uint64_t axis_stream_seed(std::uint64_t seed, std::size_t axis, std::uint64_t realization,
                               std::uint64_t task);

class MimoLoop {
 public:
  /// @param plant P, n x n row-major (causal entries; zero entries cost nothing)
  /// @param model Cfb (strictly proper entries) and the structure of Cff
  /// @param reference r_a(k) of every axis, the same length
  /// @throws ConfigError for mismatched sizes, a Cfb entry that is not strictly proper, a bad
  ///         lambda; UnstableFilterError for an unstable H.
  MimoLoop(const std::vector<TransferFunction>& plant, const MimoLoopModel& model,
           const MimoNoise& noise, std::vector<std::vector<double>> reference, std::uint64_t seed);

  std::size_t axes() const { return n_; }
  std::size_t samples() const { return reference_[0].size(); }
  /// Runs task `task` of `realization` with Cff(theta) and fills `out` (its buffers reused).
  /// @throws LengthMismatchError for a theta of the wrong size.
  void run_task(const Eigen::VectorXd& theta, std::int64_t task, std::uint64_t realization,
                MimoTaskData& out);

 private:
  struct Path {  // one non-zero entry (row, col) of a matrix of filters
    std::size_t row, col;
    Filter filter;
  };
  struct PlantPath {
    std::size_t row, col;
    Filter rest, integrators;
  };
  void begin_task(const Eigen::VectorXd& theta, std::uint64_t task, std::uint64_t realization);

  std::size_t n_;
  CffStructure cff_;
  std::vector<std::vector<double>> reference_;
  std::vector<PlantPath> plant_;
  std::vector<Path> feedback_, noise_feedback_, feedforward_;
  std::vector<Filter> noise_colour_;
  NoiseModel noise_model_;
  std::vector<double> lambda_;
  std::uint64_t seed_;
  std::vector<GaussianSource> gauss_;
  // Per-sample scratch, sized once.
  std::vector<double> u_ff_, u_fb_, u_, w_, eps_, y_, e_, coefficients_;
  std::vector<Eigen::VectorXd> entry_theta_;  // one per entry, sized once
};

}  // namespace ffrig
