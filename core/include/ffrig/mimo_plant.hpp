// The coupled stage of a multi-axis loop with its disturbance (issue 26): y = P u + v, stepped
// once per sample with every axis's u(k). The one piece of physics that MimoLoop (in-process)
// and ffrig-plant's multi-axis mode (the rig) both run, so that the rig's data are the engine's
// bit for bit. All filters are built in the constructor; a step allocates nothing.
#pragma once

#include <cstdint>
#include <vector>

#include "ffrig/filter.hpp"
#include "ffrig/mimo_loop_types.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/random.hpp"

namespace ffrig {

class MimoPlant {
 public:
  /// @param plant P, n x n row-major (causal entries; zero entries cost nothing)
  /// @param feedback Cfb, n x n row-major (the noise model S H = I filters eps through it)
  /// @throws ConfigError for mismatched sizes or a bad lambda; UnstableFilterError for an
  ///         unstable H.
  /// @param extended when given (n x n; an absent entry is 0), P realised from it
  ///        (in delta, long double, each entry's output rounded once, as
  ///        PlantEmulator's extended plant) instead of from `plant`'s double coefficients: the
  ///        exact form of a Cff with rational entries (exact_stage_extended)
  MimoPlant(const std::vector<TransferFunction>& plant,
            const std::vector<TransferFunction>& feedback, const MimoNoise& noise,
            std::uint64_t seed, const ExtendedStage& extended = {});

  std::size_t axes() const { return n_; }
  /// From rest, with axis c's noise stream axis_stream_seed(seed, c, realization, task).
  void begin_task(std::uint64_t task, std::uint64_t realization);
  /// y(k) of every axis (n values) from every u(k) (n values). Allocation-free.
  void step(const double* u, double* y);

 private:
  struct Path {  // one non-zero entry (row, col) of Cfb
    std::size_t row, col;
    Filter filter;
  };
  struct PlantPath {
    std::size_t row, col;
    Filter rest, integrators;
    bool extended = false;
    DeltaRecursion extended_plant;  // P_row,col from an ExtendedPlant (in delta, long double)
  };

  std::size_t n_;
  std::vector<PlantPath> plant_;
  std::vector<Path> noise_feedback_;
  std::vector<Filter> noise_colour_;
  NoiseModel noise_model_;
  std::vector<double> lambda_;
  std::uint64_t seed_;
  std::vector<GaussianSource> gauss_;
  std::vector<double> w_, eps_;  // per-sample scratch, sized once
};

}  // namespace ffrig
