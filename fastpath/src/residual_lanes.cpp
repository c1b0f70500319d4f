// The covariance's residual filter in one pass (residual_lanes.hpp). Every helper of the
// FFRIG_TARGET_CLONES function is inlined into it (the vzeroupper trap, target_clones.hpp).
#include "ffrig/residual_lanes.hpp"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include "ffrig/filter.hpp"
#include "ffrig/fir_kernel.hpp"
#include "lane_padding.hpp"
#include "target_clones.hpp"

namespace ffrig {
namespace {

constexpr int kTaps = 5;  // the longest FIR the lanes take (difference = 4)
constexpr int kFirs = 4;  // the most basis functions they take

// The basis's taps as the kernel takes them: tap i of function f at c[f * kTaps + i].
struct Firs {
  double c[kFirs * kTaps] = {};
  int m[kFirs] = {};
  int nf = 0;
};

// One sample k of the lanes of vector V. First the delta filter's step, the operations of
// delta_lanes (filter_lanes.cpp) in its order; its output g x goes into the history h (h[i]:
// g x at k - i). Then h x as combine_firs (fir_kernel.cpp) sums it: each FIR from 0, tap 0 up,
// taps with k - i >= 0 only (Head: k < kTaps - 1 may lack some), the FIRs' products with w from
// 0 in basis order, then x + that. Vector arithmetic is lane-wise IEEE (no contraction:
// -ffp-contract=off), so every lane gets the two scalar passes' bits.
template <int N, bool Head, typename V>
__attribute__((always_inline)) inline V residual_step(V in, const V* bv, const V* av, V* v, V* h,
                                                      const V* wv, const Firs& firs,
                                                      std::size_t k) {
  const V out = bv[0] * in + v[0];
#pragma GCC unroll 16
  for (int i = 0; i < N; ++i) v[i] += bv[i + 1] * in - av[i + 1] * out + v[i + 1];
#pragma GCC unroll 8
  for (int i = kTaps - 1; i > 0; --i) h[i] = h[i - 1];
  h[0] = out;
  V s = {};
#pragma GCC unroll 4
  for (int f = 0; f < kFirs; ++f) {
    if (f >= firs.nf) break;
    V acc = {};
#pragma GCC unroll 8
    for (int i = 0; i < kTaps; ++i)
      if (i < firs.m[f] && (!Head || static_cast<std::size_t>(i) <= k))
        acc += firs.c[f * kTaps + i] * h[i];
    s += acc * wv[f];
  }
  return in + s;
}

// The state of W = W1 + W2 lanes: W1 in one vector, the W2 after them (if any) in a second one
// whose chain runs in the first one's latency, as delta_lanes does.
template <int N, int W1, int W2>
struct ResidualState {
  static constexpr int W = W1 + W2;
  typedef double V __attribute__((vector_size(8 * W1)));
  typedef double U __attribute__((vector_size(8 * (W2 > 0 ? W2 : 1))));
  V bv[N + 1], av[N + 1], v[N + 1], hv[kTaps], wv[kFirs];
  U bu[N + 1], au[N + 1], u[N + 1], hu[kTaps], wu[kFirs];
};

template <int N, int W1, int W2, bool Head>
__attribute__((always_inline)) inline void residual_sample(ResidualState<N, W1, W2>& s,
                                                           const Firs& firs,
                                                           const double* const* x_last,
                                                           double* const* y, std::size_t k) {
  using State = ResidualState<N, W1, W2>;
  constexpr int W = State::W;
  double gathered[W];
#pragma GCC unroll 16
  for (int j = 0; j < W; ++j) gathered[j] = *(x_last[j] - k);
  typename State::V in;
  std::memcpy(&in, gathered, sizeof in);
  const typename State::V out = residual_step<N, Head>(in, s.bv, s.av, s.v, s.hv, s.wv, firs, k);
  double scattered[W];
  std::memcpy(scattered, &out, sizeof out);
  if constexpr (W2 > 0) {
    typename State::U in2;
    std::memcpy(&in2, gathered + W1, sizeof in2);
    const typename State::U out2 =
        residual_step<N, Head>(in2, s.bu, s.au, s.u, s.hu, s.wu, firs, k);
    std::memcpy(scattered + W1, &out2, sizeof out2);
  }
#pragma GCC unroll 16
  for (int j = 0; j < W; ++j) y[j][k] = scattered[j];
}

// W lanes of order N over len samples; coefficients and weights interleaved (coefficient i of
// lane j at i * W + j, weight f at f * W + j).
template <int N, int W1, int W2>
__attribute__((always_inline)) inline void residual_lanes(const double* b, const double* a,
                                                          const double* w, const Firs& firs,
                                                          const double* const* x_last,
                                                          double* const* y, std::size_t len) {
  using State = ResidualState<N, W1, W2>;
  constexpr int W = State::W;
  State s;
#pragma GCC unroll 16
  for (int i = 0; i <= N; ++i) {
    std::memcpy(&s.bv[i], b + i * W, sizeof s.bv[i]);
    std::memcpy(&s.av[i], a + i * W, sizeof s.av[i]);
    s.v[i] = typename State::V{};
    if constexpr (W2 > 0) {
      std::memcpy(&s.bu[i], b + i * W + W1, sizeof s.bu[i]);
      std::memcpy(&s.au[i], a + i * W + W1, sizeof s.au[i]);
      s.u[i] = typename State::U{};
    }
  }
  for (int i = 0; i < kTaps; ++i) {
    s.hv[i] = typename State::V{};
    s.hu[i] = typename State::U{};
  }
  for (int f = 0; f < kFirs; ++f) {
    std::memcpy(&s.wv[f], w + f * W, sizeof s.wv[f]);
    if constexpr (W2 > 0) std::memcpy(&s.wu[f], w + f * W + W1, sizeof s.wu[f]);
  }
  const std::size_t head = std::min<std::size_t>(len, kTaps - 1);
  std::size_t k = 0;
  for (; k < head; ++k) residual_sample<N, W1, W2, true>(s, firs, x_last, y, k);
  for (; k < len; ++k) residual_sample<N, W1, W2, false>(s, firs, x_last, y, k);
}

template <int W1, int W2, int... Ns>
__attribute__((always_inline)) inline void residual_lanes_of_order(
    int order, const double* b, const double* a, const double* w, const Firs& firs,
    const double* const* x_last, double* const* y, std::size_t len,
    std::integer_sequence<int, Ns...>) {
  ((order == Ns + 1 ? residual_lanes<Ns + 1, W1, W2>(b, a, w, firs, x_last, y, len) : void()), ...);
}

// One job of a group: its filter's coefficients, input, weights and output.
struct ResidualLane {
  const double* b;
  const double* a;
  const double* x_last;  // the input's last sample
  const double* w;
  double* y;
};

// One group of up to W1 + W2 lanes of the same order and length. Lanes past `count` filter
// zeros through a zero filter with zero weights into a scratch signal.
template <int W1, int W2>
__attribute__((always_inline)) inline void residual_group(int order, std::size_t len,
                                                          const Firs& firs,
                                                          const ResidualLane* lanes,
                                                          std::size_t count,
                                                          std::vector<double>& scratch) {
  constexpr int W = W1 + W2;
  const std::size_t nc = static_cast<std::size_t>(order + 1) * W;
  const std::size_t nw = static_cast<std::size_t>(kFirs) * W;
  // Scratch: the weights, the coefficients, then the idle lanes' output.
  scratch.resize(nw + 2 * nc + len);
  double* w = scratch.data();
  interleave_filters(order, W, lanes, count, w + nw, w + nw + nc);
  double* discard = w + nw + 2 * nc;
  const double* x_last[W];
  double* y[W];
  for (std::size_t j = 0; j < static_cast<std::size_t>(W); ++j) {
    for (int f = 0; f < kFirs; ++f) w[f * W + j] = j < count && f < firs.nf ? lanes[j].w[f] : 0.0;
    x_last[j] = j < count ? lanes[j].x_last : zero_signal(len) + len - 1;
    y[j] = j < count ? lanes[j].y : discard;
  }
  const double* b = w + nw;
  const double* a = b + nc;
  residual_lanes_of_order<W1, W2>(order, b, a, w, firs, x_last, y, len,
                                  std::make_integer_sequence<int, kMaxDeltaKernelOrder>{});
}

FFRIG_TARGET_CLONES
void residual_groups(int order, std::size_t len, const Firs& firs, const ResidualLane* lanes,
                     std::size_t count, bool twelve, std::vector<double>& scratch) {
  // The grouping of delta_groups (filter_lanes.cpp): 8 lanes a vector, a remainder of 9 to 12
  // as 8 + 4 in one loop where AVX-512 has the registers, a smaller one 4 lanes.
  for (std::size_t first = 0; first < count;) {
    const std::size_t left = count - first;
    if (twelve && left > 8 && left <= 12) {
      residual_group<8, 4>(order, len, firs, lanes + first, left, scratch);
      return;
    }
    const std::size_t m = std::min<std::size_t>(left, 8);
    if (m > 4)
      residual_group<8, 0>(order, len, firs, lanes + first, m, scratch);
    else
      residual_group<4, 0>(order, len, firs, lanes + first, m, scratch);
    first += m;
  }
}

// The basis's taps, or false if the lanes do not take it.
bool firs_of(const Basis& basis, Firs& firs) {
  if (basis.rational() || basis.size() > static_cast<std::size_t>(kFirs)) return false;
  firs.nf = static_cast<int>(basis.size());
  for (std::size_t f = 0; f < basis.size(); ++f) {
    const std::vector<double>& c = basis[f].psi.coefficients();
    if (c.empty() || c.size() > static_cast<std::size_t>(kTaps)) return false;
    firs.m[f] = static_cast<int>(c.size());
    std::copy(c.begin(), c.end(), firs.c + f * kTaps);
  }
  return true;
}

// The two steps themselves: the reversed copy, g on it, then the combination.
void residual_alone(const Basis& basis, const ResidualJob& job) {
  thread_local std::vector<double> v, gv;
  v.resize(job.n);
  for (std::size_t k = 0; k < job.n; ++k) v[k] = job.x[job.n - 1 - k];
  filter_signal_delta_into(*job.g, v, gv);
  basis_combination_fast_into(basis, gv.data(), job.n, v.data(), job.w, job.y);
}

}  // namespace

void residual_filters_reversed(const Basis& basis, const ResidualJob* jobs, std::size_t count) {
  Firs firs;
  const bool lanes_fit = firs_of(basis, firs);
  // The delta coefficients of each distinct filter (consecutive jobs with the same one: a lane's
  // impulse and columns), and which of them each job takes.
  thread_local std::vector<std::vector<double>> bs, as;
  thread_local std::vector<int> orders;
  thread_local std::vector<std::size_t> filter_of;
  thread_local std::vector<char> done;
  thread_local std::vector<ResidualLane> lanes;
  thread_local std::vector<double> scratch;
  filter_of.resize(count);
  std::size_t filters = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (i == 0 || jobs[i].g != jobs[i - 1].g) {
      if (bs.size() <= filters) {
        bs.resize(filters + 1);
        as.resize(filters + 1);
        orders.resize(filters + 1);
      }
      orders[filters] = delta_coefficients(*jobs[i].g, bs[filters], as[filters]);
      ++filters;
    }
    filter_of[i] = filters - 1;
  }
  done.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    if (done[i]) continue;
    const int order = orders[filter_of[i]];
    const std::size_t n = jobs[i].n;
    if (!lanes_fit || n < 2 || order < 1 || order > kMaxDeltaKernelOrder) {
      residual_alone(basis, jobs[i]);
      done[i] = 1;
      continue;
    }
    lanes.clear();
    for (std::size_t j = i; j < count; ++j)
      if (!done[j] && orders[filter_of[j]] == order && jobs[j].n == n) {
        const std::size_t f = filter_of[j];
        lanes.push_back({bs[f].data(), as[f].data(), jobs[j].x + n - 1, jobs[j].w, jobs[j].y});
        done[j] = 1;
      }
    residual_groups(order, n, firs, lanes.data(), lanes.size(), avx512_lanes(), scratch);
  }
}

}  // namespace ffrig
