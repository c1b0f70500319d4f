#include "ffrig/instruments.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "target_clones.hpp"

namespace ffrig {
namespace {

std::string format_theta(const Eigen::VectorXd& theta) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < theta.size(); ++i)
    s += fmt::format("{}{:.9g}", i ? ", " : "", theta[i]);
  return s + "]";
}

// Column = psi applied to x, written straight into the matrix column: out[k] = sum_i c_i
// x[k - i], summed from 0.0 and i = 0 up as in the textbook loop. The start-up (k < taps) is
// split off so that the steady part runs without bounds arithmetic, 16 outputs at a time in
// 4-wide vectors (lane-wise the same sums in the same order, so the same bits).
typedef double V4 __attribute__((vector_size(32)));

__attribute__((always_inline)) inline V4 load4(const double* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

__attribute__((always_inline)) inline void store4(double* p, V4 v) { std::memcpy(p, &v, sizeof v); }

FFRIG_TARGET_CLONES
void apply_fir_raw(const double* c, std::size_t m, const double* xs, std::size_t n, double* out) {
  const std::size_t head = std::min(n, m == 0 ? 0 : m - 1);
  for (std::size_t k = 0; k < head; ++k) {
    double acc = 0.0;
    for (std::size_t i = 0; i <= k; ++i) acc += c[i] * xs[k - i];
    out[k] = acc;
  }
  std::size_t k = head;
  for (; k + 16 <= n; k += 16) {
    V4 a0 = {}, a1 = {}, a2 = {}, a3 = {};
    for (std::size_t i = 0; i < m; ++i) {
      const double* p = xs + k - i;
      a0 += c[i] * load4(p);
      a1 += c[i] * load4(p + 4);
      a2 += c[i] * load4(p + 8);
      a3 += c[i] * load4(p + 12);
    }
    store4(out + k, a0);
    store4(out + k + 4, a1);
    store4(out + k + 8, a2);
    store4(out + k + 12, a3);
  }
  for (; k < n; ++k) {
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
  // The cheap exact test first (it runs at every bootstrap step); the eigenvalues only to name
  // the largest pole of an unstable filter. Where the two disagree (a pole within rounding of
  // the unit circle) the eigenvalues decide, as they always did.
  if (schur_cohn_stable(g.den())) return g;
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
