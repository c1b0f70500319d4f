// Core-internal steps every reference estimator of one task runs alike (the polynomial one,
// estimator.cpp, and the rational one, rational_estimator.cpp): the Update's header and the
// solve of (4) with its bootstrap.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "ffrig/estimator.hpp"

namespace ffrig::internal {

/// An Update with the request's fields set (method, tasks, theta^j, N, one solve so far).
Update started_update(const EstimatorConfig& config, const Instrument& instrument,
                      const TaskData& task, const TaskData* second);

/// Eq. (4) with z = instrument_at(theta^j), and for a bootstrapped instrument (Sect. V-B, Step
/// 3-4) again with z at theta^j + theta^Delta until theta^Delta settles: counts the solves and
/// sets the convergence in `u`, leaves the last instrument in `z` and the last relative step in
/// `change` (INFINITY without a bootstrap).
IvSolution bootstrapped_solve(
    const std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>& instrument_at,
    const Eigen::MatrixXd& phi, const Eigen::VectorXd& e, const EstimatorConfig& config,
    const Instrument& instrument, const std::vector<std::string>& names,
    const Eigen::VectorXd& theta, Update& u, Eigen::MatrixXd& z, double& change);

/// The smallest over the largest singular value of z with its columns scaled to unit norm: how
/// far an instrument's columns are from collinear, whatever their units (m1's choice of form for
/// a rational basis, one axis and several).
double column_scaled_rcond(Eigen::MatrixXd z);
/// `preferred` unless `fallback` is the better conditioned by column_scaled_rcond (a tie keeps
/// `preferred`).
Eigen::MatrixXd better_conditioned(Eigen::MatrixXd preferred, Eigen::MatrixXd fallback);

/// Iterative refinement of a solve of (4), `steps` times: delta += K sum_t z^T(t) (e - phi
/// delta)(t), then residual_rms for the refined delta. K is formed from sums over N samples in
/// double, with a relative error ~sqrt(N) eps that cond(R_N) amplifies (~1e-7 of delta for the
/// two-mass stage's damping parameters, 2e-5 with m1's Psi r); the residual is small, so each step
/// multiplies delta's error by that same ~1e-7. Used by the rational estimator only (the
/// polynomial results stay bit for bit).
void refine_solution(IvSolution& s, const Eigen::MatrixXd& z, const Eigen::MatrixXd& phi,
                     const Eigen::VectorXd& e, int steps);

/// K = (R^T W R)^-1 R^T W of Table I (R^-1 for n_z = n_theta; W empty = I).
Eigen::MatrixXd iv_gain(const Eigen::MatrixXd& R, const Eigen::MatrixXd& weighting);

/// r less its least-squares part along phi's columns, and the rank of phi: the residual free of
/// an update's own error phi (dtheta - delta), whose squares times rows / (rows - rank) estimate
/// sum rho^2 (a weak instrument's error does not enter lambda^). The columns are scaled to unit
/// norm first (theta's entries span 1e-8 .. 1); a rank-deficient phi (a polynomial start) is
/// projected on the span its pivoted QR resolves.
Eigen::VectorXd off_regressor(const Eigen::MatrixXd& phi, const Eigen::VectorXd& r,
                              Eigen::Index& rank);

}  // namespace ffrig::internal
