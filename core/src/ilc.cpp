#include "ffrig/ilc.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"

namespace ffrig {

TransferFunction process_sensitivity(const TransferFunction& plant,
                                     const TransferFunction& feedback) {
  return plant.feedback(feedback);
}

std::vector<double> impulse_response(const TransferFunction& g, std::size_t n) {
  std::vector<double> x(n, 0.0);
  if (n > 0) x[0] = 1.0;
  return filter_signal_extended(g, x);
}

Eigen::MatrixXd lifted_matrix(const std::vector<double>& h) {
  const auto n = static_cast<Eigen::Index>(h.size());
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index c = 0; c < n; ++c)
    for (Eigen::Index k = c; k < n; ++k) j(k, c) = h[static_cast<std::size_t>(k - c)];
  return j;
}

Eigen::MatrixXd lifted_gram(const std::vector<double>& h) {
  const std::size_t n = h.size();
  Eigen::MatrixXd g(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  // Along each diagonal d = l - k the entries are partial sums of one correlation,
  // c_d(m) = sum_{i <= m} h(d + i) h(i), with G(k, k + d) = c_d(N - 1 - k - d): the last row of
  // the diagonal takes one term, the first all of them.
  for (std::size_t d = 0; d < n; ++d) {
    double c = 0.0;
    for (std::size_t i = 0; i + d < n; ++i) {
      c += h[d + i] * h[i];
      const auto k = static_cast<Eigen::Index>(n - 1 - d - i);
      g(k, k + static_cast<Eigen::Index>(d)) = c;
      g(k + static_cast<Eigen::Index>(d), k) = c;
    }
  }
  return g;
}

NormOptimalIlc::NormOptimalIlc(std::vector<double> model_impulse, const NormOptimalWeights& w)
    : h_(std::move(model_impulse)) {
  if (h_.empty()) throw ConfigError("norm-optimal ILC: the model's impulse response is empty");
  if (!(w.wf >= 0.0) || !(w.wdf >= 0.0) || !std::isfinite(w.wf) || !std::isfinite(w.wdf))
    throw ConfigError(fmt::format(
        "norm-optimal ILC: weights must be finite and >= 0 (wf {}, wdf {})", w.wf, w.wdf));
  for (double v : h_) scale_ += v * v;
  if (!(scale_ > 0.0) || !std::isfinite(scale_))
    throw ConfigError("norm-optimal ILC: the model's impulse response is zero or not finite");
  wf_ = w.wf * scale_;
  wdf_ = w.wdf * scale_;
  lifted_ = lifted_matrix(h_);
  Eigen::MatrixXd normal = lifted_gram(h_);
  normal.diagonal().array() += wf_ + wdf_;
  normal_.compute(normal);
  if (normal_.info() != Eigen::Success)
    throw ConfigError(
        "norm-optimal ILC: J'J + Wf + WdF is not positive definite (give wf or wdf > 0)");
}

Eigen::MatrixXd NormOptimalIlc::next(const Eigen::MatrixXd& f, const Eigen::MatrixXd& e) const {
  const auto n = static_cast<Eigen::Index>(h_.size());
  if (f.rows() != n || e.rows() != n || f.cols() != e.cols())
    throw LengthMismatchError(
        fmt::format("norm-optimal ILC: f is {}x{}, e {}x{}; the model has N = {} samples", f.rows(),
                    f.cols(), e.rows(), e.cols(), n));
  // Q (f + L e) = A^-1 ((J'J + WdF) f + J' e) = A^-1 (J' (J f + e) + WdF f), A = J'J + Wf + WdF.
  const auto j = lifted_.triangularView<Eigen::Lower>();
  Eigen::MatrixXd inner = j * f;
  inner += e;
  Eigen::MatrixXd rhs = j.transpose() * inner;
  rhs += wdf_ * f;
  return normal_.solve(rhs);
}

Eigen::MatrixXd NormOptimalIlc::learning_matrix() const {
  return normal_.solve(lifted_.triangularView<Eigen::Lower>().transpose().toDenseMatrix());
}

Eigen::MatrixXd NormOptimalIlc::robustness_matrix() const {
  Eigen::MatrixXd a = lifted_gram(h_);
  a.diagonal().array() += wdf_;
  return normal_.solve(a);
}

Eigen::MatrixXd basis_regressor(const Basis& basis, const std::vector<double>& r) {
  Eigen::MatrixXd phi(static_cast<Eigen::Index>(r.size()), static_cast<Eigen::Index>(basis.size()));
  for (std::size_t i = 0; i < basis.size(); ++i) {
    const std::vector<double> col = filter_signal(TransferFunction::fir(basis[i].psi), r);
    phi.col(static_cast<Eigen::Index>(i)) =
        Eigen::Map<const Eigen::VectorXd>(col.data(), static_cast<Eigen::Index>(col.size()));
  }
  return phi;
}

BasisFunctionIlc::BasisFunctionIlc(const std::vector<double>& model_impulse,
                                   const Eigen::MatrixXd& phi) {
  const auto n = static_cast<Eigen::Index>(model_impulse.size());
  if (phi.rows() != n)
    throw LengthMismatchError(
        fmt::format("basis-function ILC: Phi has {} rows, the model's impulse response {} samples",
                    phi.rows(), n));
  // J Phi column by column (convolution with the model's impulse response).
  const Eigen::MatrixXd jphi = lifted_matrix(model_impulse).triangularView<Eigen::Lower>() * phi;
  // K = (Phi'J'J Phi)^-1 Phi'J' with the columns scaled to unit norm first: psi_a r and psi_s r
  // differ in scale by ~1e5, and unscaled normal equations would square that.
  const Eigen::VectorXd norms = jphi.colwise().norm().transpose();
  if (!(norms.array() > 0.0).all() || !norms.allFinite())
    throw ConfigError("basis-function ILC: a column of J Phi is zero or not finite");
  const Eigen::MatrixXd x = jphi * norms.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd gram = x.transpose() * x;
  Eigen::LLT<Eigen::MatrixXd> llt(gram);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(gram);
  const double cond = svd.singularValues()(0) / svd.singularValues().tail(1)(0);
  if (llt.info() != Eigen::Success || !(cond < 1e14))
    throw ConfigError(fmt::format(
        "basis-function ILC: J Phi is rank deficient (condition number of its scaled Gram "
        "matrix {:.3g})",
        cond));
  gain_ = norms.cwiseInverse().asDiagonal() * llt.solve(x.transpose());
}

Eigen::VectorXd BasisFunctionIlc::next(const Eigen::VectorXd& theta,
                                       const Eigen::VectorXd& e) const {
  if (e.size() != gain_.cols() || theta.size() != gain_.rows())
    throw LengthMismatchError(
        fmt::format("basis-function ILC: theta has {} entries and e {} samples; expected {} and {}",
                    theta.size(), e.size(), gain_.rows(), gain_.cols()));
  return theta + gain_ * e;
}

}  // namespace ffrig
