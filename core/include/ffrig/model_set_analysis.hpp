// The model-set part of an update, shared by the reference estimator and the fast path so that
// both give the same bits: the model set's output error eps_hat at theta^{j+1} and its AR noise
// colour for the covariance (robust_covariance.hpp), and the residual tests' warnings on the
// residual whitened by its known colour (residual_whitening.hpp, residual_diagnostics.hpp).
#pragma once

#include <Eigen/Core>

#include "ffrig/estimator.hpp"
#include "ffrig/robust_covariance.hpp"

namespace ffrig {

/// Fills u.diagnostics, appends the tests' warnings to u.warnings and returns the noise colour
/// (order 0 with config.noise_max_order = 0: the S H = 1 covariance). z is the instrument of
/// the last solve (N x n_z). A theta^{j+1} whose loop filter is unstable skips the analysis with
/// a warning (order 0).
NoiseColour analyse_model_set(const LoopModel& model, const EstimatorConfig& config,
                              const Instrument& instrument, const TaskData& task,
                              const Eigen::VectorXd& delta, const Eigen::MatrixXd& z, Update& u);

}  // namespace ffrig
