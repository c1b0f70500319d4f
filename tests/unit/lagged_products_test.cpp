// The one-pass lagged products against the plain lag-by-lag loop (lagged_products.hpp): the
// loops are interchanged, never the order of the additions into a sum, so the bits are equal.
#include "ffrig/lagged_products.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ffrig/random.hpp"

namespace ffrig {
namespace {

std::vector<double> noise(std::size_t n, std::uint64_t seed) {
  GaussianSource rng(seed);
  std::vector<double> v(n);
  for (double& x : v) x = rng.next() * 1e-3 + 0.25;  // a mean: the terms do not cancel
  return v;
}

TEST(LaggedProducts, EqualThePlainLoopBitForBit) {
  for (std::size_t n : {1u, 2u, 7u, 100u, 6000u}) {
    for (int lags : {0, 1, 20, 50, 150}) {
      const std::vector<double> a = noise(n, 1), b = noise(n, 2);
      std::vector<double> fast(static_cast<std::size_t>(lags) + 1, -1.0),
          plain(static_cast<std::size_t>(lags) + 1, -2.0);
      lagged_products(a.data(), b.data(), n, lags, fast.data());
      lagged_products_reference(a.data(), b.data(), n, lags, plain.data());
      for (int l = 0; l <= lags; ++l)
        ASSERT_EQ(fast[static_cast<std::size_t>(l)], plain[static_cast<std::size_t>(l)])
            << "n " << n << " lag " << l;
    }
  }
}

TEST(LaggedProducts, AreTheHandDerivedSums) {
  const std::vector<double> a{1, 2, 3}, b{4, 5, 6};
  double out[4];
  lagged_products(a.data(), b.data(), 3, 3, out);
  EXPECT_EQ(out[0], 1 * 4 + 2 * 5 + 3 * 6);
  EXPECT_EQ(out[1], 2 * 4 + 3 * 5);  // a(t) b(t - 1)
  EXPECT_EQ(out[2], 3 * 4);
  EXPECT_EQ(out[3], 0.0);  // no overlap
}

}  // namespace
}  // namespace ffrig
