// Model-based iterative learning control (ILC) in lifted form, the baselines the paper's
// data-driven tuning is compared against. Both need a model of the process sensitivity
// J = S P (from the feedforward input f [N] to the servo error [m]): the servo error of a task
// is e = e_unforced - J f, with e_unforced the error without feedforward.
//   - Norm-optimal ILC (Gunnarsson and Norrlof 2001; Bristow, Tharayil and Alleyne 2006):
//     f^{j+1} = Q (f^j + L e^j), learning a free signal f of N samples.
//   - ILC with basis functions (van de Wijdeven and Bosgra 2010, the paper's reference [5]):
//     f = Phi theta with Phi's columns psi_i r, and theta^{j+1} = theta^j + K e^j.
// Pure math: no I/O. The lifted matrices are N x N and dense, so norm-optimal ILC is for a
// moderate N (a few thousand samples: about 8 N^2 bytes per matrix, N^3 / 3 flops once).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// S P = P / (1 + P Cfb): what a feedforward input f does to the servo error (e = ... - S P f).
TransferFunction process_sensitivity(const TransferFunction& plant,
                                     const TransferFunction& feedback);

/// The first n samples of g's impulse response, g(0), g(1), ... (Filter arithmetic).
std::vector<double> impulse_response(const TransferFunction& g, std::size_t n);

/// The lifted (N x N, lower-triangular Toeplitz) matrix of a causal LTI system from its impulse
/// response h: J(k, l) = h(k - l) for k >= l, 0 above the diagonal; y = J x is the system's
/// response from rest to x(0..N-1).
Eigen::MatrixXd lifted_matrix(const std::vector<double>& h);

/// J' J for the lifted matrix of h, in O(N^2) from its Toeplitz structure instead of the O(N^3)
/// product: (J'J)(k, l) = sum_{i = 0}^{N-1-max(k,l)} h(|k-l| + i) h(i).
Eigen::MatrixXd lifted_gram(const std::vector<double>& h);

/// Scalar weights of the norm-optimal cost of the next task,
///   J(f^{j+1}) = ||e^{j+1}||^2_We + ||f^{j+1}||^2_Wf + ||f^{j+1} - f^j||^2_WdF,
/// with We = I and Wf = wf s I, WdF = wdf s I, where s = sum_k h(k)^2 (the energy of J's
/// impulse response, about the mean of J'J's diagonal) makes wf and wdf dimensionless.
struct NormOptimalWeights {
  double wf = 0.0;    ///< [-] on f itself: > 0 gives Q != I (robustness, a nonzero limit error)
  double wdf = 1e-3;  ///< [-] on the change of f: slows learning, damps noise
};

/// Norm-optimal ILC from a model h of J = S P: the f^{j+1} minimising the cost above for the
/// model, f^{j+1} = Q (f^j + L e^j) with
///   L = (J'J + Wf + WdF)^-1 J',   Q = (J'J + Wf + WdF)^-1 (J'J + WdF).
/// With the true model and Wf = 0, noise-free: e^{j+1} = (I - J L) e^j = U diag(d/(s_i^2 + d)) U'
/// e^j (J = U S V', d = wdf s), so ||e^j|| <= (d / (s_min^2 + d))^j ||e^0||. Its fixed point is the
/// ridge solution f = (J'J + Wf)^-1 J' e_unforced (Wf = 0: e -> 0 where J has full rank).
class NormOptimalIlc {
 public:
  /// @param model_impulse the model's J as an impulse response (N samples = the task length)
  /// @throws ConfigError for an empty response, negative weights, or wf = wdf = 0 with a
  /// singular J'J.
  NormOptimalIlc(std::vector<double> model_impulse, const NormOptimalWeights& weights);

  /// f^{j+1} from f^j and the measured e^j; each column of f and e is one independent run
  /// (realization) with the same model. @throws LengthMismatchError for sizes other than N.
  Eigen::MatrixXd next(const Eigen::MatrixXd& f, const Eigen::MatrixXd& e) const;
  /// L and Q as dense matrices (N x N each; for tests and analysis).
  Eigen::MatrixXd learning_matrix() const;
  Eigen::MatrixXd robustness_matrix() const;
  std::size_t samples() const { return h_.size(); }
  /// s = sum h^2, the scale of wf and wdf.
  double scale() const { return scale_; }

 private:
  std::vector<double> h_;
  Eigen::MatrixXd lifted_;  // J, lower triangular
  double scale_ = 0.0;
  double wf_ = 0.0, wdf_ = 0.0;         // absolute: weights times scale_
  Eigen::LLT<Eigen::MatrixXd> normal_;  // of J'J + Wf + WdF
};

/// Phi: column i is psi_i r (Cff's response to r per unit theta_i), N x n_theta.
Eigen::MatrixXd basis_regressor(const Basis& basis, const std::vector<double>& r);

/// ILC with basis functions: f = Phi theta, and from a model J of S P
///   theta^{j+1} = theta^j + K e^j,   K = (Phi'J'J Phi)^-1 Phi'J'
/// (the norm-optimal update restricted to span(Phi), We = I). Noise-free, with the true plant
/// e(theta) = J_true Phi (theta0 - theta) when theta0 is in the model set, so
///   theta^{j+1} - theta0 = (I - K J_true Phi) (theta^j - theta0):
/// the true model gives theta0 after one update; a model J = J_true / c gives
/// I - K J_true Phi = (1 - c) I, so |1 - c| per update (c in (0, 2) converges, to theta0).
class BasisFunctionIlc {
 public:
  /// @param model_impulse the model's J as an impulse response (N samples)
  /// @param phi basis_regressor of the task's reference (N x n_theta)
  /// @throws LengthMismatchError if phi has not N rows; ConfigError if J Phi has not full rank.
  BasisFunctionIlc(const std::vector<double>& model_impulse, const Eigen::MatrixXd& phi);
  /// theta^{j+1} from theta^j and the measured e^j (N samples).
  Eigen::VectorXd next(const Eigen::VectorXd& theta, const Eigen::VectorXd& e) const;
  /// K (n_theta x N).
  const Eigen::MatrixXd& gain() const { return gain_; }

 private:
  Eigen::MatrixXd gain_;
};

}  // namespace ffrig
