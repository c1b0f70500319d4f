#include "ffrig/theory.hpp"

#include <Eigen/LU>

#include "ffrig/filter.hpp"

namespace ffrig {

std::optional<Eigen::MatrixXd> asymptotic_covariance(Method method, const LoopModel& model,
                                                     const std::vector<double>& r, double lambda,
                                                     const TheoryPoint& at) {
  if (method == Method::kLeastSquares) return std::nullopt;
  const double N = static_cast<double>(r.size());
  const Eigen::MatrixXd phi_r = basis_filtered(model.basis, process_sensitivity(model), r);
  Eigen::MatrixXd z;
  switch (method) {
    case Method::kMethod1:
      z = basis_applied(model.basis, r);
      break;
    case Method::kProposed:
      z = basis_filtered(model.basis, inverse_loop_filter(model, at.theta_instrument), r);
      break;
    case Method::kOptimal:
    case Method::kMethod2:
      z = phi_r;
      break;
    case Method::kLeastSquares:
      break;
  }
  const Eigen::MatrixXd R = z.transpose() * phi_r / N;
  Eigen::MatrixXd J = z.transpose() * z / N;
  if (method == Method::kMethod2) {
    // The second task's phi_2 = phi_r + Psi (Cfb + Cff)^-1 eps_2: its noise adds
    // lambda^2 sum_k g_k g_k^T to E phi_2^T phi_2 and nothing to E phi_2^T phi_r.
    std::vector<double> impulse(r.size(), 0.0);
    impulse[0] = 1.0;
    const Eigen::MatrixXd g =
        basis_filtered(model.basis, inverse_loop_filter(model, at.theta_task), impulse);
    J += lambda * lambda * g.transpose() * g;
  }
  const Eigen::MatrixXd Rinv = R.inverse();
  return Eigen::MatrixXd(lambda * lambda * Rinv * J * Rinv.transpose());
}

}  // namespace ffrig
