// basis_applied_fast_into (fir_kernel.hpp). Every helper of the FFRIG_TARGET_CLONES function is
// inlined into it (the vzeroupper trap, target_clones.hpp).
#include "ffrig/fir_kernel.hpp"

#include <algorithm>
#include <cstring>

#include "target_clones.hpp"

namespace ffrig {
namespace {

// Column = psi applied to x, written straight into the matrix column: out[k] = sum_i c_i
// x[k - i], summed from 0.0 and i = 0 up as in core's textbook loop. The start-up (k < taps) is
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

// basis_combination_fast_into's kernel for nf FIRs c[f] of m[f] taps (nf <= kMaxCombined).
constexpr std::size_t kMaxCombined = 16;

FFRIG_TARGET_CLONES
void combine_fir_raw(const double* const* c, const std::size_t* m, std::size_t nf, const double* w,
                     const double* xs, std::size_t n, const double* a, double* out) {
  std::size_t head = 0;  // before it, some FIR is still in its start-up
  for (std::size_t f = 0; f < nf; ++f) head = std::max(head, m[f] == 0 ? 0 : m[f] - 1);
  head = std::min(head, n);
  // One output: each FIR as apply_fir_raw sums it (from 0.0, tap 0 up, taps k - i >= 0 only),
  // the products with w from 0.0 in basis order (Eigen's gemv), then a[k] + that.
  const auto one = [&](std::size_t k) {
    double combined = 0.0;
    for (std::size_t f = 0; f < nf; ++f) {
      double acc = 0.0;
      for (std::size_t i = 0; i < m[f] && i <= k; ++i) acc += c[f][i] * xs[k - i];
      combined += acc * w[f];
    }
    out[k] = a[k] + combined;
  };
  std::size_t k = 0;
  for (; k < head; ++k) one(k);
  // 16 outputs at a time: four independent chains per FIR, as in apply_fir_raw.
  for (; k + 16 <= n; k += 16) {
    V4 s0 = {}, s1 = {}, s2 = {}, s3 = {};
    for (std::size_t f = 0; f < nf; ++f) {
      V4 a0 = {}, a1 = {}, a2 = {}, a3 = {};
      for (std::size_t i = 0; i < m[f]; ++i) {
        const double* p = xs + k - i;
        const double ci = c[f][i];
        a0 += ci * load4(p);
        a1 += ci * load4(p + 4);
        a2 += ci * load4(p + 8);
        a3 += ci * load4(p + 12);
      }
      s0 += a0 * w[f];
      s1 += a1 * w[f];
      s2 += a2 * w[f];
      s3 += a3 * w[f];
    }
    store4(out + k, load4(a + k) + s0);
    store4(out + k + 4, load4(a + k + 4) + s1);
    store4(out + k + 8, load4(a + k + 8) + s2);
    store4(out + k + 12, load4(a + k + 12) + s3);
  }
  for (; k < n; ++k) one(k);
}

}  // namespace

void basis_combination_fast_into(const Basis& basis, const double* x, std::size_t n,
                                 const double* a, const double* w, double* out) {
  const std::size_t nf = basis.size();
  // Not the table's sizes, or one sample (Eigen then takes a dot product, another order): the
  // matrix and Eigen's product themselves.
  if (nf > kMaxCombined || n <= 1) {
    thread_local Eigen::MatrixXd p;
    basis_applied_fast_into(basis, x, n, p);
    const auto len = static_cast<Eigen::Index>(n);
    const auto nt = static_cast<Eigen::Index>(nf);
    Eigen::Map<Eigen::VectorXd>(out, len) =
        Eigen::Map<const Eigen::VectorXd>(a, len) + p * Eigen::Map<const Eigen::VectorXd>(w, nt);
    return;
  }
  const double* c[kMaxCombined];
  std::size_t m[kMaxCombined];
  for (std::size_t f = 0; f < nf; ++f) {
    c[f] = basis[f].psi.coefficients().data();
    m[f] = basis[f].psi.size();
  }
  combine_fir_raw(c, m, nf, w, x, n, a, out);
}

void basis_applied_fast_into(const Basis& basis, const double* x, std::size_t n,
                             Eigen::MatrixXd& out) {
  out.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(basis.size()));
  for (std::size_t i = 0; i < basis.size(); ++i) {
    const Polynomial& psi = basis[i].psi;
    apply_fir_raw(psi.coefficients().data(), psi.size(), x, n,
                  out.col(static_cast<Eigen::Index>(i)).data());
  }
}

}  // namespace ffrig
