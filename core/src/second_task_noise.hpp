// Table I's covariance term of an instrument that carries a second task's noise (`m2`: z =
// phi_r + k eps_2, eps_2 independent of the first task's), shared by the polynomial theory
// (theory.cpp) and the rational one (rational_theory.cpp), which differ only in the filter k.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "ffrig/instruments.hpp"
#include "ffrig/theory.hpp"

namespace ffrig::internal {

/// x[n - 1], ..., x[0].
std::vector<double> time_reversed(const double* x, std::size_t n);

/// The noise part of y per unit eps: S H (1 for S H = 1); nullopt for NoiseModel::kNone.
std::optional<TransferFunction> output_noise_filter(const LoopModel& model,
                                                    const TheorySettings& settings);

/// q(d) = sum_tau h(tau) k(tau + d), d = -(n - 1) .. n - 1 (row n - 1 + d), for every column of
/// k and each of `lags` delayed copies (instrument lags: q shifted by the lag): E sum_s w_n w_n^T
/// ~ N lambda^2 Q^T Q with w_n the second task's instrument noise through the adjoint of h.
/// h_of(x) applies the residual filter h to x from rest; k_of(x) applies the instrument's noise
/// path (column i, n x n_theta) to x from rest.
Eigen::MatrixXd second_task_noise_lags(
    std::size_t n, int lags,
    const std::function<std::vector<double>(const std::vector<double>&)>& h_of,
    const std::function<Eigen::MatrixXd(const std::vector<double>&)>& k_of);

}  // namespace ffrig::internal
