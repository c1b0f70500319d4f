#include "ffrig/instruments.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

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

// Column = psi applied to x, written straight into the matrix column: out[k] = sum_i c_i
// x[k - i], summed from i = 0 up as in the textbook loop. The start-up (k < taps) is split off
// so that the steady part runs without bounds arithmetic; for the usual short psi the tap count
// is a template parameter, so the taps unroll and the loop over k vectorises (same sums in the
// same order, so the same bits).
template <std::size_t M>
__attribute__((always_inline)) inline void fir_steady(const double* c, const double* xs,
                                                      double* out, std::size_t head,
                                                      std::size_t n) {
  double cc[M];
  for (std::size_t i = 0; i < M; ++i) cc[i] = c[i];
  for (std::size_t k = head; k < n; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i < M; ++i) acc += cc[i] * xs[k - i];
    out[k] = acc;
  }
}

template <std::size_t... Ms>
__attribute__((always_inline)) inline bool fir_steady_fixed(std::size_t m, const double* c,
                                                            const double* xs, double* out,
                                                            std::size_t head, std::size_t n,
                                                            std::index_sequence<Ms...>) {
  return ((m == Ms + 1 ? (fir_steady<Ms + 1>(c, xs, out, head, n), true) : false) || ...);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void apply_fir_raw(const double* c, std::size_t m, const double* xs, std::size_t n, double* out) {
  const std::size_t head = std::min(n, m == 0 ? 0 : m - 1);
  for (std::size_t k = 0; k < head; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i <= k; ++i) acc += c[i] * xs[k - i];
    out[k] = acc;
  }
  if (fir_steady_fixed(m, c, xs, out, head, n, std::make_index_sequence<8>{})) return;
  for (std::size_t k = head; k < n; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i < m; ++i) acc += c[i] * xs[k - i];
    out[k] = acc;
  }
}

void apply_fir(const Polynomial& psi, const double* x, std::size_t n, double* out) {
  apply_fir_raw(psi.coefficients().data(), psi.size(), x, n, out);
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
  Eigen::MatrixXd out;
  basis_applied_into(basis, x.data(), x.size(), out);
  return out;
}

void basis_applied_into(const Basis& basis, const double* x, std::size_t n, Eigen::MatrixXd& out) {
  out.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(basis.size()));
  for (std::size_t i = 0; i < basis.size(); ++i)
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
