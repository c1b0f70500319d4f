// The fast path's FIR of Psi x (fir_kernel.hpp) against core's plain form and the textbook
// convolution, bit for bit: the same sums in the same order.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/fir_kernel.hpp"
#include "ffrig/instruments.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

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
      EXPECT_TRUE(test::same_bits(fast.col(col).data(), core.col(col).data(), n))
          << "psi " << i << ", n " << n;
      // The textbook sum, from 0.0 and the first tap up: the same order, so the same bits.
      const std::vector<double> textbook = test::convolve(basis[i].psi.coefficients(), x, n);
      EXPECT_TRUE(test::same_bits(core.col(col).data(), textbook.data(), n))
          << "psi " << i << ", n " << n;
    }
  }
}

TEST(FirKernel, CombinationEqualsEigensProductOnCoresMatrixBitForBit) {
  // a + Psi(x) w as the covariance forms it (batched_estimator.cpp; core's
  // residual_filter_applied): with the paper's basis, one of five functions up to 20 taps, and
  // lengths around the 16-sample blocks and the start-up; w with a zero (signed zeros kept).
  const Basis paper({difference_basis("a", 2, 1e-3), difference_basis("s", 4, 1e-3)});
  std::vector<BasisFunction> functions = paper.functions();
  for (std::size_t taps : {1u, 7u, 20u}) {
    const std::vector<double> c = test::noise(taps, 500 + taps);
    functions.push_back({"f" + std::to_string(taps), Polynomial(c)});
  }
  const Basis wide(functions);
  for (const Basis* basis : {&paper, &wide})
    for (std::size_t n : {0u, 1u, 2u, 3u, 7u, 15u, 16u, 17u, 19u, 21u, 35u, 1003u}) {
      const std::vector<double> x = test::noise(n, n + 11), a = test::noise(n, n + 12);
      std::vector<double> w = test::noise(basis->size(), n + 13);
      w[0] *= 1e-6;
      if (basis->size() > 2) w[2] = 0.0;
      std::vector<double> fast(n);
      basis_combination_fast_into(*basis, x.data(), n, a.data(), w.data(), fast.data());
      Eigen::MatrixXd p;
      basis_applied_into(*basis, x.data(), n, p);
      const auto len = static_cast<Eigen::Index>(n);
      const Eigen::VectorXd ref =
          Eigen::Map<const Eigen::VectorXd>(a.data(), len) +
          p * Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
      EXPECT_TRUE(test::same_bits(fast.data(), ref.data(), n))
          << basis->size() << " functions, n " << n;
    }
}

}  // namespace
}  // namespace ffrig
