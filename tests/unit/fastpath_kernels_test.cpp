// The fast path's kernels against core's plain forms: the FIR of Psi x and the interleaved
// closed loops bit for bit (the same sums in the same order), the SSE2 error statistics to the
// rounding bound of a reordered sum. (The SIMD filter lanes: filter_test.cpp, DeltaLanes.*.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "ffrig/closed_loop.hpp"
#include "ffrig/error_stats.hpp"
#include "ffrig/error_stats_fast.hpp"
#include "ffrig/fir_kernel.hpp"
#include "ffrig/instruments.hpp"
#include "ffrig/interleaved_loop.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

bool same_bits(const double* a, const double* b, std::size_t n) {
  return n == 0 || std::memcmp(a, b, n * sizeof(double)) == 0;
}
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && same_bits(a.data(), b.data(), a.size());
}

TEST(FirKernel, FastEqualsCoreAndTheTextbookConvolutionBitForBit) {
  // FIRs from 1 to 20 taps (the paper's differences and longer ones) on lengths around the
  // 16-sample blocks and the start-up, including shorter signals than the filter.
  std::vector<BasisFunction> functions = {difference_basis("a", 2, 1e-3),
                                          difference_basis("s", 4, 1e-3)};
  for (std::size_t taps : {1u, 7u, 20u}) {
    const std::vector<double> c = test::noise(taps, 300 + taps);
    functions.push_back({"f" + std::to_string(taps), Polynomial(c)});
  }
  const Basis basis(functions);
  for (std::size_t n : {0u, 1u, 3u, 15u, 16u, 17u, 19u, 35u, 1003u}) {
    const std::vector<double> x = test::noise(n, n + 1);
    Eigen::MatrixXd fast, core;
    basis_applied_fast_into(basis, x.data(), n, fast);
    basis_applied_into(basis, x.data(), n, core);
    ASSERT_EQ(fast.rows(), static_cast<Eigen::Index>(n));
    ASSERT_EQ(fast.cols(), static_cast<Eigen::Index>(basis.size()));
    for (std::size_t i = 0; i < basis.size(); ++i) {
      const auto col = static_cast<Eigen::Index>(i);
      EXPECT_TRUE(same_bits(fast.col(col).data(), core.col(col).data(), n))
          << "psi " << i << ", n " << n;
      // The textbook sum, from 0.0 and the first tap up: the same order, so the same bits.
      const std::vector<double> textbook = test::convolve(basis[i].psi.coefficients(), x, n);
      EXPECT_TRUE(same_bits(core.col(col).data(), textbook.data(), n))
          << "psi " << i << ", n " << n;
    }
  }
}

TEST(ErrorStats, HandDerivedValues) {
  const ErrorStats s = error_stats({3.0, -4.0});
  EXPECT_EQ(s.rms, std::sqrt(12.5));
  EXPECT_EQ(s.max_abs, 4.0);
  const ErrorStats f = error_stats_fast({3.0, -4.0, 0.0, 0.0, 1.0});
  EXPECT_EQ(f.rms, std::sqrt(26.0 / 5.0));  // every partial sum here is exact
  EXPECT_EQ(f.max_abs, 4.0);
  EXPECT_EQ(error_stats({}).rms, 0.0);
  EXPECT_EQ(error_stats_fast({}).max_abs, 0.0);
}

TEST(ErrorStats, FastAgreesWithThePlainSumToTheRoundingBound) {
  // The maximum is order-free: the same bits. The sums of squares differ in order only; each of
  // n non-negative terms summed in any order is within gamma_{n-1} ~ (n - 1) u of the exact sum
  // (u = 2^-53), and the division and the square root add u each, so the two RMS values differ
  // by at most (n + 4) u of the RMS.
  constexpr double kU = 0x1.0p-53;
  for (std::size_t n : {1u, 3u, 4u, 5u, 7u, 64u, 1001u, 100003u}) {
    std::vector<double> e = test::noise(n, 77 + n);
    for (std::size_t k = 0; k < n; k += 5) e[k] *= 1e3;  // a spread of magnitudes
    const ErrorStats ref = error_stats(e), fast = error_stats_fast(e);
    EXPECT_EQ(std::memcmp(&ref.max_abs, &fast.max_abs, sizeof(double)), 0) << n;
    EXPECT_LE(std::abs(fast.rms - ref.rms), (static_cast<double>(n) + 4.0) * kU * ref.rms) << n;
  }
}

TEST(InterleavedLoop, EveryLaneIsRunTaskBitForBit) {
  const RigConfig c = paper_setup();
  constexpr std::size_t kLanes = 3;
  std::vector<std::unique_ptr<FeedbackFeedforwardController>> ctrl;
  std::vector<std::unique_ptr<PlantEmulator>> plant;
  for (std::size_t l = 0; l < kLanes; ++l) {
    ctrl.push_back(
        std::make_unique<FeedbackFeedforwardController>(c.feedback, c.basis, reference_signal(c)));
    plant.push_back(std::make_unique<PlantEmulator>(true_plant(c), c.noise, c.feedback, c.seed));
  }
  const Eigen::VectorXd thetas[kLanes] = {c.theta_init, c.theta0, 0.5 * (c.theta_init + c.theta0)};
  TaskData out[kLanes];
  LoopLane lanes[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l)
    lanes[l] = {ctrl[l].get(), plant[l].get(), &thetas[l], static_cast<std::int64_t>(l + 2),
                10 + l,        &out[l]};
  run_tasks(lanes, kLanes);
  for (std::size_t l = 0; l < kLanes; ++l) {
    const TaskData alone = test::paper_task(c, thetas[l], lanes[l].task, lanes[l].realization);
    EXPECT_EQ(out[l].task, alone.task) << l;
    EXPECT_EQ(out[l].theta, alone.theta) << l;
    EXPECT_TRUE(same_bits(out[l].r, alone.r)) << l;
    EXPECT_TRUE(same_bits(out[l].u, alone.u)) << l;
    EXPECT_TRUE(same_bits(out[l].y, alone.y)) << l;
    EXPECT_TRUE(same_bits(out[l].e, alone.e)) << l;
  }
  EXPECT_FALSE(same_bits(out[0].y, out[1].y));  // the lanes really are different loops
}

}  // namespace
}  // namespace ffrig
