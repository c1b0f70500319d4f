// The pieces of sandwich_covariance (estimator.hpp): its two long sums and the covariance from
// them. The fast path (covariance_lanes.hpp) forms the sums of many updates at once, with the
// same bits, and finishes each with sandwich_from_sums.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace ffrig {

/// sum_k (N - k) h_k^2 over the impulse response h_0 .. h_{N-1}, k ascending.
double impulse_energy(const std::vector<double>& impulse);

/// lambda_hat^2 K gram K^T with lambda_hat^2 = residual_squares / energy (returned in `lambda2`
/// if given); gram = sum_s w(s) w(s)^T as Eigen forms it (reversed_filtered^T
/// reversed_filtered).
Eigen::MatrixXd sandwich_from_sums(const Eigen::MatrixXd& gain, const Eigen::MatrixXd& gram,
                                   double residual_squares, double energy,
                                   double* lambda2 = nullptr);

}  // namespace ffrig
