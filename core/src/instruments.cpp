#include "ffrig/instruments.hpp"

#include <fmt/format.h>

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

// Column = psi applied to x, written straight into the matrix column. The same sums in the
// same order as the textbook loop, with the start-up (k < taps) split off so that the steady
// part runs without bounds arithmetic.
void apply_fir(const Polynomial& psi, const std::vector<double>& x, double* out) {
  const std::size_t n = x.size();
  const std::size_t m = psi.size();
  const double* c = psi.coefficients().data();
  const double* xs = x.data();
  const std::size_t head = std::min(n, m == 0 ? 0 : m - 1);
  for (std::size_t k = 0; k < head; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i <= k; ++i) acc += c[i] * xs[k - i];
    out[k] = acc;
  }
  for (std::size_t k = head; k < n; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i < m; ++i) acc += c[i] * xs[k - i];
    out[k] = acc;
  }
}

}  // namespace

TransferFunction inverse_loop_filter(const LoopModel& model, const Eigen::VectorXd& theta) {
  const Polynomial f = model.basis.feedforward(theta);
  const Polynomial& nc = model.feedback.num();
  const Polynomial& dc = model.feedback.den();
  const Polynomial den = nc + dc * f;
  if (den[0] == 0.0)
    throw ConfigError("(Cfb + Cff(theta))^-1 is not causal at theta = " + format_theta(theta));
  TransferFunction g(dc, den);
  const double pole = g.max_pole_magnitude();
  if (!(pole < 1.0))
    throw UnstableFilterError("(Cfb + Cff(theta))^-1 at theta = " + format_theta(theta), pole);
  return g;
}

TransferFunction process_sensitivity(const LoopModel& model) {
  if (!model.true_plant)
    throw ConfigError("the optimal instrument needs the true plant P, which this model lacks");
  return model.true_plant->feedback(model.feedback);
}

Eigen::MatrixXd basis_applied(const Basis& basis, const std::vector<double>& x) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(x.size()), static_cast<Eigen::Index>(basis.size()));
  for (std::size_t i = 0; i < basis.size(); ++i)
    apply_fir(basis[i].psi, x, out.col(static_cast<Eigen::Index>(i)).data());
  return out;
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
