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
// split off so that the steady part runs without bounds arithmetic, 16 outputs at a time in two
// 8-wide vectors (one AVX-512 register each, two AVX2 ones; lane-wise the same sums in the same
// order, so the same bits whatever the width). The FIRs of a basis run in one pass: sample
// x[k - i] is loaded once for tap i of every FIR.
typedef double V8 __attribute__((vector_size(64)));
constexpr std::size_t kBlock = 16;  // outputs per step: two V8

__attribute__((always_inline)) inline V8 load8(const double* p) {
  V8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

__attribute__((always_inline)) inline void store8(double* p, V8 v) { std::memcpy(p, &v, sizeof v); }

// FIR f at output k in the scalar order (from 0.0, tap 0 up, taps with k - i >= 0 only).
__attribute__((always_inline)) inline double fir_at(const double* c, std::size_t m,
                                                    const double* xs, std::size_t k) {
  double acc = 0.0;
  for (std::size_t i = 0; i < m && i <= k; ++i) acc += c[i] * xs[k - i];
  return acc;
}

// The largest start-up of nf FIRs: before it, some FIR still lacks taps.
__attribute__((always_inline)) inline std::size_t start_up(const std::size_t* m, std::size_t nf,
                                                           std::size_t n) {
  std::size_t head = 0;
  for (std::size_t f = 0; f < nf; ++f) head = std::max(head, m[f] == 0 ? 0 : m[f] - 1);
  return std::min(head, n);
}

// acc[f][0..1] = FIR f on outputs k .. k + 15, NF FIRs (NF > 0: that many, known at compile
// time; 0: nf of them, at most kMaxCombined), the taps of all in one loop.
constexpr std::size_t kMaxCombined = 16;
template <std::size_t NF>
__attribute__((always_inline)) inline void firs_block(const double* const* c, const std::size_t* m,
                                                      std::size_t nf, std::size_t taps,
                                                      const double* xs, std::size_t k,
                                                      V8 (*acc)[2]) {
  const std::size_t count = NF > 0 ? NF : nf;
  for (std::size_t f = 0; f < count; ++f) acc[f][0] = acc[f][1] = V8{};
  for (std::size_t i = 0; i < taps; ++i) {
    const double* p = xs + k - i;
    const V8 x0 = load8(p), x1 = load8(p + 8);
#pragma GCC unroll 4
    for (std::size_t f = 0; f < count; ++f)
      if (i < m[f]) {
        const double ci = c[f][i];
        acc[f][0] += ci * x0;
        acc[f][1] += ci * x1;
      }
  }
}

template <std::size_t NF>
__attribute__((always_inline)) inline void apply_firs(const double* const* c, const std::size_t* m,
                                                      std::size_t nf, const double* xs,
                                                      std::size_t n, double* const* out) {
  const std::size_t count = NF > 0 ? NF : nf;
  const std::size_t head = start_up(m, count, n);
  std::size_t taps = 0;
  for (std::size_t f = 0; f < count; ++f) taps = std::max(taps, m[f]);
  std::size_t k = 0;
  for (; k < head; ++k)
    for (std::size_t f = 0; f < count; ++f) out[f][k] = fir_at(c[f], m[f], xs, k);
  V8 acc[NF > 0 ? NF : kMaxCombined][2];
  for (; k + kBlock <= n; k += kBlock) {
    firs_block<NF>(c, m, nf, taps, xs, k, acc);
    for (std::size_t f = 0; f < count; ++f) {
      store8(out[f] + k, acc[f][0]);
      store8(out[f] + k + 8, acc[f][1]);
    }
  }
  for (; k < n; ++k)
    for (std::size_t f = 0; f < count; ++f) out[f][k] = fir_at(c[f], m[f], xs, k);
}

FFRIG_TARGET_CLONES
void apply_firs_raw(const double* const* c, const std::size_t* m, std::size_t nf, const double* xs,
                    std::size_t n, double* const* out) {
  switch (nf) {
    case 1:
      return apply_firs<1>(c, m, nf, xs, n, out);
    case 2:
      return apply_firs<2>(c, m, nf, xs, n, out);
    case 3:
      return apply_firs<3>(c, m, nf, xs, n, out);
    case 4:
      return apply_firs<4>(c, m, nf, xs, n, out);
    default:
      return apply_firs<0>(c, m, nf, xs, n, out);
  }
}

// basis_combination_fast_into's kernel for nf FIRs c[f] of m[f] taps (nf <= kMaxCombined).
template <std::size_t NF>
__attribute__((always_inline)) inline void combine_firs(const double* const* c,
                                                        const std::size_t* m, std::size_t nf,
                                                        const double* w, const double* xs,
                                                        std::size_t n, const double* a,
                                                        double* out) {
  const std::size_t count = NF > 0 ? NF : nf;
  const std::size_t head = start_up(m, count, n);
  std::size_t taps = 0;
  for (std::size_t f = 0; f < count; ++f) taps = std::max(taps, m[f]);
  // One output: each FIR as apply_firs sums it, the products with w from 0.0 in basis order
  // (Eigen's gemv), then a[k] + that.
  const auto one = [&](std::size_t k) {
    double combined = 0.0;
    for (std::size_t f = 0; f < count; ++f) combined += fir_at(c[f], m[f], xs, k) * w[f];
    out[k] = a[k] + combined;
  };
  std::size_t k = 0;
  for (; k < head; ++k) one(k);
  V8 acc[NF > 0 ? NF : kMaxCombined][2];
  for (; k + kBlock <= n; k += kBlock) {
    firs_block<NF>(c, m, nf, taps, xs, k, acc);
    V8 s0 = {}, s1 = {};
    for (std::size_t f = 0; f < count; ++f) {
      s0 += acc[f][0] * w[f];
      s1 += acc[f][1] * w[f];
    }
    store8(out + k, load8(a + k) + s0);
    store8(out + k + 8, load8(a + k + 8) + s1);
  }
  for (; k < n; ++k) one(k);
}

FFRIG_TARGET_CLONES
void combine_firs_raw(const double* const* c, const std::size_t* m, std::size_t nf, const double* w,
                      const double* xs, std::size_t n, const double* a, double* out) {
  switch (nf) {
    case 1:
      return combine_firs<1>(c, m, nf, w, xs, n, a, out);
    case 2:
      return combine_firs<2>(c, m, nf, w, xs, n, a, out);
    case 3:
      return combine_firs<3>(c, m, nf, w, xs, n, a, out);
    case 4:
      return combine_firs<4>(c, m, nf, w, xs, n, a, out);
    default:
      return combine_firs<0>(c, m, nf, w, xs, n, a, out);
  }
}

// The basis's taps as the kernels take them (nf <= kMaxCombined).
void taps_of(const Basis& basis, const double** c, std::size_t* m) {
  for (std::size_t f = 0; f < basis.size(); ++f) {
    c[f] = basis[f].psi.coefficients().data();
    m[f] = basis[f].psi.size();
  }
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
  taps_of(basis, c, m);
  combine_firs_raw(c, m, nf, w, x, n, a, out);
}

void basis_applied_fast_into(const Basis& basis, const double* x, std::size_t n,
                             Eigen::MatrixXd& out) {
  out.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(basis.size()));
  // Up to kMaxCombined functions a pass (the columns are independent: any grouping, the same
  // bits).
  for (std::size_t first = 0; first < basis.size(); first += kMaxCombined) {
    const std::size_t nf = std::min(kMaxCombined, basis.size() - first);
    const double* c[kMaxCombined];
    std::size_t m[kMaxCombined];
    double* cols[kMaxCombined];
    for (std::size_t f = 0; f < nf; ++f) {
      const Polynomial& psi = basis[first + f].psi;
      c[f] = psi.coefficients().data();
      m[f] = psi.size();
      cols[f] = out.col(static_cast<Eigen::Index>(first + f)).data();
    }
    apply_firs_raw(c, m, nf, x, n, cols);
  }
}

}  // namespace ffrig
