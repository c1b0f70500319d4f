// The plain data of a multi-axis loop (issue 26): one task of every axis, the disturbance, and
// the seed of each axis's noise stream. Shared by MimoLoop, MimoPlant and the rig.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "ffrig/plant.hpp"
#include "ffrig/transfer_function.hpp"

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

}  // namespace ffrig
