// The residual whitened by its known colour (residual_whitening.hpp).
#include "ffrig/residual_whitening.hpp"

#include <fmt/format.h>

#include <Eigen/QR>
#include <cmath>
#include <complex>

#include "ffrig/errors.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/filter.hpp"

namespace ffrig {

namespace {

// Roots of F1 within this of z = 1 are the basis' differences (a root of multiplicity k is
// split by ~eps^(1/k) when computed; k <= 4 here), matched by zeros of u - F1 y.
constexpr double kUnitRootTolerance = 1e-4;

}  // namespace

TransferFunction inverse_feedforward_numerator(const Polynomial& f, const TransferFunction& h) {
  if (f[0] == 0.0)
    throw ConfigError("1 / Cff(theta^{j+1}) is not causal (Cff's q^0 coefficient is 0)");
  double worst = 0.0;
  for (const std::complex<double>& z : f.roots_in_z())
    if (std::abs(z - 1.0) > kUnitRootTolerance) worst = std::max(worst, std::abs(z));
  if (!(worst < 1.0))
    throw UnstableFilterError("1 / Cff(theta^{j+1}) (the noise model's whitening filter)", worst);
  return TransferFunction(h.den(), h.num() * f);
}

namespace {

TransferFunction inverse_feedforward(const LoopModel& model, const TransferFunction& h,
                                     const Eigen::VectorXd& theta_next) {
  return inverse_feedforward_numerator(model.basis.feedforward(theta_next), h);
}

// y = G x from rest in the delta-operator form: poles at or next to z = 1 stay well
// conditioned (beyond the delta kernels' order it runs the extended shift form).
void apply(const TransferFunction& g, const std::vector<double>& x, std::vector<double>& out) {
  filter_signal_delta_into(g, x, out);
}

}  // namespace

TransferFunction whitening_filter(const LoopModel& model, NoiseModel noise_model,
                                  const TransferFunction& noise_filter,
                                  const Eigen::VectorXd& theta_next) {
  // The same split as the covariance's (estimator.cpp): c = S H for white or coloured v, else 1.
  if (!sensitivity_coloured(noise_model)) return inverse_loop_filter(model, theta_next);
  const TransferFunction h =
      noise_model == NoiseModel::kColoured ? noise_filter : TransferFunction{};
  return inverse_feedforward(model, h, theta_next);
}

std::vector<double> whiten_sequence(const LoopModel& model, NoiseModel noise_model,
                                    const TransferFunction& noise_filter,
                                    const Eigen::VectorXd& theta, const Eigen::VectorXd& theta_next,
                                    const std::vector<double>& x) {
  std::vector<double> out;
  if (!sensitivity_coloured(noise_model)) {
    // G^-1 = (Cfb + Cff(theta^j)) / (Cfb + F1) = 1 - Psi theta^Delta g1: the covariance's own
    // residual filter (estimator.hpp) with g1 for g and -theta^Delta for theta^Delta.
    residual_filter_applied(model.basis, inverse_loop_filter(model, theta_next), TransferFunction{},
                            theta - theta_next, x, out);
    return out;
  }
  const Polynomial loop =
      model.feedback.num() + model.feedback.den() * model.basis.feedforward(theta);
  apply(TransferFunction(loop, model.feedback.den())
            .series(whitening_filter(model, noise_model, noise_filter, theta_next)),
        x, out);
  return out;
}

std::vector<double> whitened_residual(const LoopModel& model, NoiseModel noise_model,
                                      const TransferFunction& noise_filter, const TaskData& task,
                                      const Eigen::VectorXd& delta) {
  const Eigen::VectorXd theta_next = task.theta + delta;
  const TransferFunction q = whitening_filter(model, noise_model, noise_filter, theta_next);
  const std::size_t n = task.samples();
  const auto N = static_cast<Eigen::Index>(n);
  // s = u - F1 y with u = Cfb e + Cff(theta^j) r recomputed (TaskData::u may be absent).
  std::vector<double> s, w;
  apply(model.feedback, task.e, s);
  const Eigen::MatrixXd psi_r = basis_applied(model.basis, task.r);
  const Eigen::MatrixXd psi_y = basis_applied(model.basis, task.y);
  Eigen::Map<Eigen::VectorXd>(s.data(), N) += psi_r * task.theta - psi_y * theta_next;
  apply(q, s, w);
  // B = Q Psi y_hat with y_hat = (Cfb + Cff(theta^j)) / (Cfb + F1) r = r - Psi delta g1 r, the
  // model's reference-driven output: Q Psi y itself carries Q Psi S v, which is correlated with
  // eps (the jerk column differentiates it) and would take a part of eps out with the
  // projection (header).
  std::vector<double> column(n), filtered;
  filter_signal_delta_into(inverse_loop_filter(model, theta_next), task.r, filtered);
  const Eigen::MatrixXd psi_g1_r = basis_applied(model.basis, filtered);
  Eigen::Map<Eigen::VectorXd>(column.data(), N) =
      Eigen::Map<const Eigen::VectorXd>(task.r.data(), N) - psi_g1_r * delta;
  const Eigen::MatrixXd psi_y_hat = basis_applied(model.basis, column);
  Eigen::MatrixXd b(N, psi_y_hat.cols());
  for (Eigen::Index c = 0; c < psi_y_hat.cols(); ++c) {
    Eigen::Map<Eigen::VectorXd>(column.data(), N) = psi_y_hat.col(c);
    apply(q, column, filtered);
    b.col(c) = Eigen::Map<const Eigen::VectorXd>(filtered.data(), N);
  }
  const Eigen::VectorXd scale = column_rms(b);
  for (Eigen::Index c = 0; c < b.cols(); ++c)
    if (scale[c] > 0.0) b.col(c) /= scale[c];
  const Eigen::Map<const Eigen::VectorXd> wv(w.data(), N);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(b);
  const Eigen::VectorXd beta = qr.solve(wv);
  std::vector<double> out(n);
  Eigen::Map<Eigen::VectorXd>(out.data(), N) = wv - b * beta;
  return out;
}

}  // namespace ffrig
