// The SIMD lanes of core's delta-operator filter (filter_lanes.hpp). Every helper of the
// FFRIG_TARGET_CLONES function is inlined into it (the vzeroupper trap, target_clones.hpp).
#include "ffrig/filter_lanes.hpp"

#include <algorithm>
#include <cstring>
#include <string>
#include <utility>

#include "ffrig/errors.hpp"
#include "lane_padding.hpp"
#include "target_clones.hpp"

namespace ffrig {
namespace {

// delta_fixed on W = W1 + W2 signals at once, one per SIMD lane (GCC vector extensions: the
// compiler splits a vector into the registers the target has): lanes 0 .. W1-1 in one vector,
// the W2 after them (if any) in a second one whose add chain runs in the first one's latency (a
// sample's chain is ~15 dependent adds and multiplies; 8 lanes leave room for 4 more). Lane j
// runs exactly the scalar kernel's operations in the same order; vector arithmetic is lane-wise
// IEEE, and the library is compiled with -ffp-contract=off (no FMA), so every lane gets the
// scalar kernel's bits whatever the batch and the machine. Sample k of every lane is gathered
// from its own signal and scattered back in the loop (shuffles, off the floating-point ports):
// no interleaved copies of the signals. The coefficients are interleaved (coefficient i of lane
// j at i * W + j).
template <int N, int W1, int W2>
__attribute__((always_inline)) inline void delta_lanes(const double* b, const double* a,
                                                       const double* const* x, double* const* y,
                                                       std::size_t len) {
  constexpr int W = W1 + W2;
  typedef double V __attribute__((vector_size(8 * W1)));
  typedef double U __attribute__((vector_size(8 * (W2 > 0 ? W2 : 1))));
  V bv[N + 1], av[N + 1], v[N + 1];
  U bu[N + 1], au[N + 1], u[N + 1];
#pragma GCC unroll 16
  for (int i = 0; i <= N; ++i) {
    std::memcpy(&bv[i], b + i * W, sizeof(V));
    std::memcpy(&av[i], a + i * W, sizeof(V));
    v[i] = V{};
    if constexpr (W2 > 0) {
      std::memcpy(&bu[i], b + i * W + W1, sizeof(U));
      std::memcpy(&au[i], a + i * W + W1, sizeof(U));
      u[i] = U{};
    }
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
    if constexpr (W2 > 0) {
      U in2;
      std::memcpy(&in2, gathered + W1, sizeof(U));
      const U out2 = bu[0] * in2 + u[0];
#pragma GCC unroll 16
      for (int i = 0; i < N; ++i) u[i] += bu[i + 1] * in2 - au[i + 1] * out2 + u[i + 1];
      std::memcpy(scattered + W1, &out2, sizeof(U));
    }
#pragma GCC unroll 16
    for (int j = 0; j < W; ++j) y[j][k] = scattered[j];
  }
}

template <int W1, int W2, int... Ns>
__attribute__((always_inline)) inline void delta_lanes_of_order(int order, const double* b,
                                                                const double* a,
                                                                const double* const* x,
                                                                double* const* y, std::size_t len,
                                                                std::integer_sequence<int, Ns...>) {
  ((order == Ns + 1 ? delta_lanes<Ns + 1, W1, W2>(b, a, x, y, len) : void()), ...);
}

// One group of up to W1 + W2 lanes of the same order and length. Lanes past `count` filter
// zeros through a zero filter into a scratch signal.
template <int W1, int W2>
__attribute__((always_inline)) inline void delta_group(int order, std::size_t len,
                                                       const DeltaLane* lanes, std::size_t count,
                                                       std::vector<double>& scratch) {
  constexpr int W = W1 + W2;
  const std::size_t nc = static_cast<std::size_t>(order + 1) * W;
  scratch.resize(2 * nc + len);
  double* b = scratch.data();
  double* a = b + nc;
  double* discard = a + nc;
  const double* zeros = zero_signal(len);
  interleave_filters(order, W, lanes, count, b, a);
  const double* x[W];
  double* y[W];
  for (std::size_t j = 0; j < static_cast<std::size_t>(W); ++j) {
    const bool live = j < count;
    x[j] = live ? lanes[j].x : zeros;
    y[j] = live ? lanes[j].y : discard;
  }
  delta_lanes_of_order<W1, W2>(order, b, a, x, y, len,
                               std::make_integer_sequence<int, kMaxDeltaKernelOrder>{});
}

// One clone per ISA (target_clones.hpp); every helper below is inlined into it.

FFRIG_TARGET_CLONES
void delta_groups(int order, std::size_t len, const DeltaLane* lanes, std::size_t count,
                  bool twelve, std::vector<double>& scratch) {
  // 8 lanes fill an AVX-512 register (two AVX2 ones); a remainder of 9 to 12 runs as 8 + 4 in
  // one loop where AVX-512 has the registers for it (AVX2's 16 would spill), a smaller one
  // takes 4 lanes.
  while (count > 0) {
    if (twelve && count > 8 && count <= 12) {
      delta_group<8, 4>(order, len, lanes, count, scratch);
      count = 0;
    } else if (count > 4) {
      const std::size_t m = std::min<std::size_t>(count, 8);
      delta_group<8, 0>(order, len, lanes, m, scratch);
      lanes += m;
      count -= m;
    } else {
      delta_group<4, 0>(order, len, lanes, count, scratch);
      count = 0;
    }
  }
}

}  // namespace

void delta_filter_lanes(int order, std::size_t len, const DeltaLane* lanes, std::size_t count) {
  if (order < 1 || order > kMaxDeltaKernelOrder)
    throw ConfigError("delta_filter_lanes: order " + std::to_string(order) + " is not in 1.." +
                      std::to_string(kMaxDeltaKernelOrder));
  if (count == 1) {  // one lane: the scalar kernel, no interleaving (the same bits)
    delta_filter(order, lanes[0].b, lanes[0].a, lanes[0].x, lanes[0].y, len);
    return;
  }
  thread_local std::vector<double> scratch;  // no allocation once it has grown
  delta_groups(order, len, lanes, count, avx512_lanes(), scratch);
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
    if (i > 0 && g[i] == g[i - 1]) {  // the same filter again (the covariance's passes)
      orders[i] = orders[i - 1];
      bs[i] = bs[i - 1];
      as[i] = as[i - 1];
    } else {
      orders[i] = delta_coefficients(*g[i], bs[i], as[i]);
    }
    out[i]->resize(x[i]->size());
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (done[i]) continue;
    const int n = orders[i];
    const std::size_t len = x[i]->size();
    if (n == 0 || n > kMaxDeltaKernelOrder) {  // no kernel to share: core's one-signal form
      filter_signal_delta_into(*g[i], *x[i], *out[i]);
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

}  // namespace ffrig
