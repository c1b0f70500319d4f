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

}  // namespace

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
