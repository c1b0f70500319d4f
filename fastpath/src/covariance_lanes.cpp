// The covariance's sums in SIMD lanes, one update a lane (covariance_lanes.hpp). Every helper of
// an FFRIG_TARGET_CLONES function is inlined into it (the vzeroupper trap, target_clones.hpp).
#include "ffrig/covariance_lanes.hpp"

#include <algorithm>
#include <cstring>

#include "lane_padding.hpp"
#include "target_clones.hpp"

namespace ffrig {
namespace {

// Four updates side by side; vector arithmetic is lane-wise IEEE and the library is compiled
// with -ffp-contract=off, so each lane runs core's scalar operations in core's order.
typedef double V4 __attribute__((vector_size(32)));
constexpr std::size_t kLanes = 4;

__attribute__((always_inline)) inline V4 gather(const double* const* x, std::size_t k) {
  const double g[kLanes] = {x[0][k], x[1][k], x[2][k], x[3][k]};
  V4 v;
  std::memcpy(&v, g, sizeof v);
  return v;
}

// impulse_energy: energy += (N - k) h_k h_k, k ascending. Lanes past the live ones read a zero
// signal of the same length.
FFRIG_TARGET_CLONES
void energy_lanes(const double* const* h, std::size_t n, double* out) {
  V4 e = {};
  for (std::size_t k = 0; k < n; ++k) {
    const V4 x = gather(h, k);
    const double w = static_cast<double>(n - k);
    e += w * x * x;
  }
  std::memcpy(out, &e, sizeof e);
}

// Eigen's R^T R for N x 2 matrices R (columns c0, c1): for each block of kc samples (Eigen's
// gemm blocking), its gebp kernel sums the block from 0 in sample order, one accumulator per
// entry (no FMA: c += a b as a multiply, then an add), and adds the block's sum to the entry,
// which starts at 0. Entry (1, 0) is the same sum as (0, 1) (a b = b a exactly).
FFRIG_TARGET_CLONES
void gram2_lanes(const double* const* c0, const double* const* c1, std::size_t n, std::size_t kc,
                 double* s00, double* s01, double* s11) {
  V4 r00 = {}, r01 = {}, r11 = {};
  for (std::size_t k2 = 0; k2 < n; k2 += kc) {
    const std::size_t end = std::min(n, k2 + kc);
    V4 b00 = {}, b01 = {}, b11 = {};
    for (std::size_t k = k2; k < end; ++k) {
      const V4 x0 = gather(c0, k), x1 = gather(c1, k);
      b00 += x0 * x0;
      b01 += x0 * x1;
      b11 += x1 * x1;
    }
    r00 += b00;
    r01 += b01;
    r11 += b11;
  }
  std::memcpy(s00, &r00, sizeof r00);
  std::memcpy(s01, &r01, sizeof r01);
  std::memcpy(s11, &r11, sizeof r11);
}

// Below EIGEN_GEMM_TO_COEFFBASED_THRESHOLD (rows + 4 < 20) Eigen takes its coefficient-based
// product; a margin keeps every such length on Eigen.
constexpr Eigen::Index kShortProduct = 32;

// The samples Eigen's gemm takes per block for a 2 x 2 result of depth n.
std::size_t gemm_block_depth(std::size_t n) {
  Eigen::Index kc = static_cast<Eigen::Index>(n), mc = 2, nc = 2;
  Eigen::internal::computeProductBlockingSizes<double, double, 1>(kc, mc, nc, Eigen::Index{1});
  return static_cast<std::size_t>(std::max<Eigen::Index>(kc, 1));
}

// Calls run(index, m) for groups of m <= kLanes of the items 0 .. count-1 that have the same
// length(j) (each once, every group started at its first item), and length(j) == 0 marks one
// that no lane takes.
template <typename Length, typename Run>
void in_groups(std::size_t count, Length length, Run run) {
  thread_local std::vector<char> done;
  done.assign(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    if (done[i] || length(i) == 0) continue;
    std::size_t index[kLanes] = {}, m = 0;
    for (std::size_t j = i; j < count && m < kLanes; ++j)
      if (!done[j] && length(j) == length(i)) {
        index[m++] = j;
        done[j] = 1;
      }
    run(index, m);
  }
}

}  // namespace

void impulse_energies(const std::vector<double>* const* impulse, std::size_t count, double* out) {
  for (std::size_t i = 0; i < count; ++i)
    if (impulse[i]->empty()) out[i] = 0.0;  // impulse_energy's empty sum
  in_groups(
      count, [&](std::size_t j) { return impulse[j]->size(); },
      [&](const std::size_t* index, std::size_t m) {
        const std::size_t n = impulse[index[0]]->size();
        const double* h[kLanes];
        for (std::size_t j = 0; j < kLanes; ++j)
          h[j] = j < m ? impulse[index[j]]->data() : zero_signal(n);
        double e[kLanes];
        energy_lanes(h, n, e);
        for (std::size_t j = 0; j < m; ++j) out[index[j]] = e[j];
      });
}

void gram_matrices(const Eigen::MatrixXd* const* r, std::size_t count,
                   Eigen::MatrixXd* const* out) {
  // Eigen forms a product this short coefficient by coefficient (another order), and one of
  // another width by another kernel: those are Eigen's own.
  const auto lanes_length = [&](std::size_t j) -> std::size_t {
    return r[j]->cols() == 2 && r[j]->rows() >= kShortProduct
               ? static_cast<std::size_t>(r[j]->rows())
               : 0;
  };
  for (std::size_t i = 0; i < count; ++i)
    if (lanes_length(i) == 0) *out[i] = r[i]->transpose() * *r[i];
  in_groups(count, lanes_length, [&](const std::size_t* index, std::size_t m) {
    const std::size_t n = lanes_length(index[0]);
    const double* c0[kLanes];
    const double* c1[kLanes];
    for (std::size_t j = 0; j < kLanes; ++j) {
      c0[j] = j < m ? r[index[j]]->col(0).data() : zero_signal(n);
      c1[j] = j < m ? r[index[j]]->col(1).data() : zero_signal(n);
    }
    double s00[kLanes], s01[kLanes], s11[kLanes];
    gram2_lanes(c0, c1, n, gemm_block_depth(n), s00, s01, s11);
    for (std::size_t j = 0; j < m; ++j) {
      Eigen::MatrixXd& s = *out[index[j]];
      s.resize(2, 2);
      s << s00[j], s01[j], s01[j], s11[j];
    }
  });
}

}  // namespace ffrig
