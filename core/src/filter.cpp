#include "ffrig/filter.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <utility>

#include "ffrig/errors.hpp"
#include "target_clones.hpp"

namespace ffrig {

template <typename Real>
BasicFilter<Real>::BasicFilter(const TransferFunction& g) {
  const int n = std::max(0, g.order());
  b_.assign(n + 1, 0.0);
  a_.assign(n + 1, 0.0);
  for (int i = 0; i <= n; ++i) {
    b_[i] = g.num()[i];
    a_[i] = g.den()[i];
  }
  state_.assign(n, Real(0));
  fir_ = g.den().trimmed().size() <= 1;
}

template <typename Real>
void BasicFilter<Real>::reset() {
  std::fill(state_.begin(), state_.end(), Real(0));
}

template <typename Real>
void BasicFilter<Real>::set_fir_numerator(const std::vector<double>& num) {
  if (!fir_) throw ConfigError("set_fir_numerator: the filter is not FIR");
  if (num.size() > b_.size())
    throw ConfigError("set_fir_numerator: numerator of " + std::to_string(num.size()) +
                      " coefficients does not fit a filter of order " + std::to_string(order()));
  for (std::size_t i = 0; i < b_.size(); ++i) b_[i] = i < num.size() ? num[i] : 0.0;
}

template class BasicFilter<double>;
template class BasicFilter<long double>;

namespace {

// BasicFilter::step's kernel for a fixed order: the same operations in the same order (so the
// same bits), with the state in a local array the compiler can address directly instead of
// through a vector. About four times faster than stepping for the order-7 filters of the
// estimators.
template <typename Real, int N>
void filter_fixed(const double* b, const double* a, const double* x, double* y, std::size_t len) {
  Real s[N];
  for (int i = 0; i < N; ++i) s[i] = 0;
  for (std::size_t k = 0; k < len; ++k) {
    const Real xx = x[k];
    const Real yy = b[0] * xx + s[0];
    for (int i = 0; i + 1 < N; ++i) s[i] = b[i + 1] * xx - a[i + 1] * yy + s[i + 1];
    s[N - 1] = b[N] * xx - a[N] * yy;
    y[k] = static_cast<double>(yy);
  }
}

template <typename Real>
using FixedKernel = void (*)(const double*, const double*, const double*, double*, std::size_t);
template <typename Real>
constexpr FixedKernel<Real> kFixedKernels[] = {nullptr,
                                               filter_fixed<Real, 1>,
                                               filter_fixed<Real, 2>,
                                               filter_fixed<Real, 3>,
                                               filter_fixed<Real, 4>,
                                               filter_fixed<Real, 5>,
                                               filter_fixed<Real, 6>,
                                               filter_fixed<Real, 7>,
                                               filter_fixed<Real, 8>,
                                               filter_fixed<Real, 9>,
                                               filter_fixed<Real, 10>,
                                               filter_fixed<Real, 11>,
                                               filter_fixed<Real, 12>};

template <typename Real>
void filter_into(const TransferFunction& g, const std::vector<double>& x,
                 std::vector<double>& out) {
  BasicFilter<Real> f(g);
  out.resize(x.size());
  const int n = f.order();
  if (n >= 1 && n < static_cast<int>(std::size(kFixedKernels<Real>))) {
    kFixedKernels<Real>[n](f.b().data(), f.a().data(), x.data(), out.data(), x.size());
    return;
  }
  for (std::size_t k = 0; k < x.size(); ++k) out[k] = f.step(x[k]);
}

// The delta-operator kernel: direct form II transposed with accumulators for delays.
// b[j], a[j] are the coefficients of delta^-j (a[0] == 1). Each accumulator adds its increment
// (small next to the state for poles near z = 1) as one term: that keeps the accuracy.
template <int N>
void delta_fixed(const double* b, const double* a, const double* x, double* y, std::size_t len) {
  double v[N + 1];
  for (int i = 0; i <= N; ++i) v[i] = 0;  // v[N] stays 0: the last accumulator has no successor
  for (std::size_t k = 0; k < len; ++k) {
    const double in = x[k];
    const double out = b[0] * in + v[0];
    for (int i = 0; i < N; ++i) v[i] += b[i + 1] * in - a[i + 1] * out + v[i + 1];
    y[k] = out;
  }
}

constexpr FixedKernel<double> kDeltaKernels[] = {
    nullptr,         delta_fixed<1>,  delta_fixed<2>, delta_fixed<3>, delta_fixed<4>,
    delta_fixed<5>,  delta_fixed<6>,  delta_fixed<7>, delta_fixed<8>, delta_fixed<9>,
    delta_fixed<10>, delta_fixed<11>, delta_fixed<12>};
constexpr int kMaxDeltaOrder = static_cast<int>(std::size(kDeltaKernels)) - 1;

// delta_fixed on W signals at once, one per SIMD lane (GCC vector extensions: the compiler
// splits a W-wide vector into the registers the target has). Lane j runs exactly the scalar
// kernel's operations in the same order; vector arithmetic is lane-wise IEEE, and the library
// is compiled with -ffp-contract=off (no FMA), so every lane gets the scalar kernel's bits
// whatever the batch and the machine. Sample k of every lane is gathered from its own signal
// and scattered back in the loop (shuffles, off the floating-point ports): no interleaved
// copies of the signals. The coefficients are interleaved (coefficient i of lane j at
// i * W + j).
template <int N, int W>
__attribute__((always_inline)) inline void delta_lanes(const double* b, const double* a,
                                                       const double* const* x, double* const* y,
                                                       std::size_t len) {
  typedef double V __attribute__((vector_size(8 * W)));
  V bv[N + 1], av[N + 1], v[N + 1];
#pragma GCC unroll 16
  for (int i = 0; i <= N; ++i) {
    std::memcpy(&bv[i], b + i * W, sizeof(V));
    std::memcpy(&av[i], a + i * W, sizeof(V));
    v[i] = V{};
  }
  for (std::size_t k = 0; k < len; ++k) {
    double gathered[W];
#pragma GCC unroll 16
    for (int j = 0; j < W; ++j) gathered[j] = x[j][k];
    V in;
    std::memcpy(&in, gathered, sizeof(V));
    const V out = bv[0] * in + v[0];
    // Unrolled, so that the state stays in registers.
#pragma GCC unroll 16
    for (int i = 0; i < N; ++i) v[i] += bv[i + 1] * in - av[i + 1] * out + v[i + 1];
    double scattered[W];
    std::memcpy(scattered, &out, sizeof(V));
#pragma GCC unroll 16
    for (int j = 0; j < W; ++j) y[j][k] = scattered[j];
  }
}

template <int W, int... Ns>
__attribute__((always_inline)) inline void delta_lanes_of_order(int order, const double* b,
                                                                const double* a,
                                                                const double* const* x,
                                                                double* const* y, std::size_t len,
                                                                std::integer_sequence<int, Ns...>) {
  ((order == Ns + 1 ? delta_lanes<Ns + 1, W>(b, a, x, y, len) : void()), ...);
}

// One group of up to W lanes of the same order and length. Lanes past `count` filter zeros
// through a zero filter into a scratch signal.
template <int W>
__attribute__((always_inline)) inline void delta_group(int order, std::size_t len,
                                                       const DeltaLane* lanes, std::size_t count,
                                                       std::vector<double>& scratch) {
  const std::size_t nc = static_cast<std::size_t>(order + 1) * W;
  scratch.resize(2 * nc + 2 * len);
  double* b = scratch.data();
  double* a = b + nc;
  double* zeros = a + nc;
  double* discard = zeros + len;
  std::fill(zeros, zeros + len, 0.0);
  const double* x[W];
  double* y[W];
  for (std::size_t j = 0; j < static_cast<std::size_t>(W); ++j) {
    const bool live = j < count;
    for (int i = 0; i <= order; ++i) {
      b[i * W + j] = live ? lanes[j].b[i] : 0.0;
      a[i * W + j] = live ? lanes[j].a[i] : 0.0;
    }
    x[j] = live ? lanes[j].x : zeros;
    y[j] = live ? lanes[j].y : discard;
  }
  delta_lanes_of_order<W>(order, b, a, x, y, len,
                          std::make_integer_sequence<int, kMaxDeltaOrder>{});
}

// One clone per ISA (target_clones.hpp); every helper below is inlined into it.

FFRIG_TARGET_CLONES
void delta_groups(int order, std::size_t len, const DeltaLane* lanes, std::size_t count,
                  std::vector<double>& scratch) {
  // 8 lanes fill an AVX-512 register (two AVX2 ones); a smaller remainder takes 4 lanes.
  while (count > 0) {
    if (count > 4) {
      const std::size_t m = std::min<std::size_t>(count, 8);
      delta_group<8>(order, len, lanes, m, scratch);
      lanes += m;
      count -= m;
    } else {
      delta_group<4>(order, len, lanes, count, scratch);
      count = 0;
    }
  }
}

// p(q^-1) of degree <= n as q^n p(q^-1) = sum_j c_j delta^j with q = 1 + delta:
// c_j = sum_k p_k C(n - k, j), in long double.
void to_delta(const Polynomial& p, int n, long double* c) {
  for (int j = 0; j <= n; ++j) c[j] = 0;
  for (int k = 0; k <= n && k < static_cast<int>(p.size()); ++k) {
    long double binom = 1;  // C(n - k, j)
    const int m = n - k;
    for (int j = 0; j <= m; ++j) {
      c[j] += static_cast<long double>(p[k]) * binom;
      binom = binom * (m - j) / (j + 1);
    }
  }
}

}  // namespace

int delta_coefficients(const TransferFunction& g, std::vector<double>& b, std::vector<double>& a) {
  const int n = std::max(0, g.order());
  thread_local std::vector<long double> cb, ca;
  cb.resize(n + 1);
  ca.resize(n + 1);
  b.resize(n + 1);
  a.resize(n + 1);
  to_delta(g.num(), n, cb.data());
  to_delta(g.den(), n, ca.data());
  // Coefficient of delta^-j is c_{n-j}; normalise by the leading one (a_0 of the shift form).
  const long double lead = ca[n];
  for (int j = 0; j <= n; ++j) {
    b[j] = static_cast<double>(cb[n - j] / lead);
    a[j] = static_cast<double>(ca[n - j] / lead);
  }
  a[0] = 1.0;
  return n;
}

int max_delta_kernel_order() { return kMaxDeltaOrder; }

void delta_filter(int order, const double* b, const double* a, const double* x, double* y,
                  std::size_t len) {
  if (order < 1 || order > kMaxDeltaOrder)
    throw ConfigError("delta_filter: order " + std::to_string(order) + " is not in 1.." +
                      std::to_string(kMaxDeltaOrder));
  kDeltaKernels[order](b, a, x, y, len);
}

void delta_filter_lanes(int order, std::size_t len, const DeltaLane* lanes, std::size_t count) {
  if (order < 1 || order > kMaxDeltaOrder)
    throw ConfigError("delta_filter_lanes: order " + std::to_string(order) + " is not in 1.." +
                      std::to_string(kMaxDeltaOrder));
  if (count == 1) {  // one lane: the scalar kernel, no interleaving (the same bits)
    kDeltaKernels[order](lanes[0].b, lanes[0].a, lanes[0].x, lanes[0].y, len);
    return;
  }
  thread_local std::vector<double> scratch;  // no allocation once it has grown
  delta_groups(order, len, lanes, count, scratch);
}

void filter_signal_delta_into(const TransferFunction& g, const std::vector<double>& x,
                              std::vector<double>& out) {
  std::vector<double>* outs[] = {&out};
  const std::vector<double>* xs[] = {&x};
  const TransferFunction* gs[] = {&g};
  filter_signals_delta(gs, xs, outs, 1);
}

void filter_signals_delta(const TransferFunction* const* g, const std::vector<double>* const* x,
                          std::vector<double>* const* out, std::size_t count) {
  // Coefficients of every job, then the jobs grouped by (order, length) into lanes.
  thread_local std::vector<std::vector<double>> bs, as;
  thread_local std::vector<int> orders;
  thread_local std::vector<DeltaLane> lanes;
  thread_local std::vector<char> done;
  if (bs.size() < count) {
    bs.resize(count);
    as.resize(count);
  }
  orders.resize(count);
  done.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    orders[i] = delta_coefficients(*g[i], bs[i], as[i]);
    out[i]->resize(x[i]->size());
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (done[i]) continue;
    const int n = orders[i];
    const std::size_t len = x[i]->size();
    if (n == 0) {
      for (std::size_t k = 0; k < len; ++k) (*out[i])[k] = bs[i][0] * (*x[i])[k];
      done[i] = 1;
      continue;
    }
    if (n > kMaxDeltaOrder) {
      filter_into<long double>(*g[i], *x[i], *out[i]);  // beyond the table: extended shift form
      done[i] = 1;
      continue;
    }
    lanes.clear();
    for (std::size_t j = i; j < count; ++j)
      if (!done[j] && orders[j] == n && x[j]->size() == len) {
        lanes.push_back({bs[j].data(), as[j].data(), x[j]->data(), out[j]->data()});
        done[j] = 1;
      }
    delta_filter_lanes(n, len, lanes.data(), lanes.size());
  }
}

void filter_signal_into(const TransferFunction& g, const std::vector<double>& x,
                        std::vector<double>& out) {
  filter_into<double>(g, x, out);
}

std::vector<double> filter_signal(const TransferFunction& g, const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_into(g, x, out);
  return out;
}

void filter_signal_extended_into(const TransferFunction& g, const std::vector<double>& x,
                                 std::vector<double>& out) {
  filter_into<long double>(g, x, out);
}

std::vector<double> filter_signal_extended(const TransferFunction& g,
                                           const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_extended_into(g, x, out);
  return out;
}

}  // namespace ffrig
