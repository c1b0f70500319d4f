#include "ffrig/instruments.hpp"

#include <fmt/format.h>

#include "ffrig/basis_advice.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"

namespace ffrig {
namespace {

std::string format_theta(const Eigen::VectorXd& theta) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < theta.size(); ++i)
    s += fmt::format("{}{:.9g}", i ? ", " : "", theta[i]);
  return s + "]";
}

// out[k] = sum_i c_i x[k - i] from rest, summed from 0.0 and i = 0 up (the fast path's 4-wide
// FIR, fastpath/fir_kernel.hpp, gives the same bits).
void apply_fir(const Polynomial& psi, const double* x, std::size_t n, double* out) {
  const double* c = psi.coefficients().data();
  const std::size_t m = psi.size();
  for (std::size_t k = 0; k < n; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i < m && i <= k; ++i) acc += c[i] * x[k - i];
    out[k] = acc;
  }
}

}  // namespace

TransferFunction inverse_loop_filter(const LoopModel& model, const Eigen::VectorXd& theta) {
  const Polynomial& nc = model.feedback.num();
  const Polynomial& dc = model.feedback.den();
  // Polynomial Cff = F: Dc / (Nc + Dc F). Rational Cff = B/A: Dc A / (Nc A + Dc B).
  Polynomial num = dc, den;
  if (model.basis.rational()) {
    const Polynomial a = model.basis.denominator_polynomial(theta);
    num = dc * a;
    den = nc * a + dc * model.basis.numerator_polynomial(theta);
  } else {
    den = nc + dc * model.basis.feedforward(theta);
  }
  if (den[0] == 0.0)
    throw ConfigError("(Cfb + Cff(theta))^-1 is not causal at theta = " + format_theta(theta));
  TransferFunction g(num, den);
  // The cheap exact test first (it runs at every bootstrap step); the eigenvalues only to name
  // the largest pole of an unstable filter. Where the two disagree (a pole within rounding of
  // the unit circle) the eigenvalues decide, as they always did.
  if (schur_cohn_stable(g.den())) return g;
  const double pole = g.max_pole_magnitude();
  if (!(pole < 1.0))
    throw UnstableLoopFilterError("(Cfb + Cff(theta))^-1 at theta = " + format_theta(theta), pole,
                                  unstable_loop_filter_advice(model.basis, theta, pole));
  return g;
}

TransferFunction process_sensitivity(const LoopModel& model) {
  if (!model.true_plant)
    throw ConfigError("the optimal instrument needs the true plant P, which this model lacks");
  return model.true_plant->feedback(model.feedback);
}

Eigen::MatrixXd basis_applied(const Basis& basis, const std::vector<double>& x) {
  Eigen::MatrixXd out;
  basis_applied_into(basis, x.data(), x.size(), out);
  return out;
}

void basis_applied_into(const Basis& basis, const double* x, std::size_t n, Eigen::MatrixXd& out) {
  // The numerator functions psi_i (all of a polynomial basis).
  out.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(basis.numerator_size()));
  for (std::size_t i = 0; i < basis.numerator_size(); ++i)
    apply_fir(basis[i].psi, x, n, out.col(static_cast<Eigen::Index>(i)).data());
}

Eigen::MatrixXd basis_filtered(const Basis& basis, const TransferFunction& g,
                               const std::vector<double>& x) {
  thread_local std::vector<double> filtered;  // scratch: no allocation once it has grown
  filter_signal_delta_into(g, x, filtered);
  return basis_applied(basis, filtered);
}

Eigen::MatrixXd with_lags(const Eigen::MatrixXd& z, int lags) {
  if (lags < 0) throw ConfigError("instrument_lags must be >= 0");
  if (lags == 0) return z;
  const Eigen::Index n = z.rows(), m = z.cols();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, m * (lags + 1));
  for (int l = 0; l <= lags; ++l)
    if (l < n) out.block(l, l * m, n - l, m) = z.topRows(n - l);
  return out;
}

}  // namespace ffrig
