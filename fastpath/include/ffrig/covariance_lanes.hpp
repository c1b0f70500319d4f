// The sums of the calibrated covariance (sandwich_covariance, ffrig/estimator.hpp) for many
// updates at once: each is a long sequential sum whose order fixes its bits, so one update's
// sums wait on the latency of every add; side by side in SIMD lanes, one lane per update, they
// run in the time of one. Lane i gives bit for bit what core gives for update i alone
// (tests/unit/covariance_lanes_test.cpp).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace ffrig {

/// out[i] = impulse_energy(*impulse[i]) (ffrig/sandwich_sums.hpp), bit for bit.
void impulse_energies(const std::vector<double>* const* impulse, std::size_t count, double* out);

/// *out[i] = r[i]->transpose() * *r[i], bit for bit as Eigen forms it in sandwich_covariance
/// (its blocking of the samples, Eigen's computeProductBlockingSizes, and its order of the sums
/// within a block). Matrices of two columns run in lanes; any other width is Eigen's product.
void gram_matrices(const Eigen::MatrixXd* const* r, std::size_t count, Eigen::MatrixXd* const* out);

}  // namespace ffrig
