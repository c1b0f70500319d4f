#include "ffrig/polynomial.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace ffrig {
namespace {

TEST(Polynomial, ProductIsConvolution) {
  // (1 - q^-1)^2 = 1 - 2q^-1 + q^-2, by hand.
  const Polynomial d({1.0, -1.0});
  EXPECT_EQ((d * d).coefficients(), (std::vector<double>{1.0, -2.0, 1.0}));
  // (1 + 2q^-1)(3 - q^-1 + 4q^-2) = 3 + 5q^-1 + 2q^-2 + 8q^-3
  EXPECT_EQ((Polynomial({1, 2}) * Polynomial({3, -1, 4})).coefficients(),
            (std::vector<double>{3, 5, 2, 8}));
}

TEST(Polynomial, SumAndScale) {
  EXPECT_EQ((Polynomial({1, 2}) + Polynomial({0, 0, 3})).coefficients(),
            (std::vector<double>{1, 2, 3}));
  EXPECT_EQ((Polynomial({1, 2}) - Polynomial({1, 2})).coefficients(), (std::vector<double>{0, 0}));
  EXPECT_EQ((2.0 * Polynomial({1, -3})).coefficients(), (std::vector<double>{2, -6}));
}

TEST(Polynomial, EvaluatesAtOneAndAtZ) {
  const Polynomial p({1.0, -2.0, 1.0});
  EXPECT_EQ(p.at_one(), 0.0);
  // p(z) = 1 - 2/z + 1/z^2 at z = 2: 1 - 1 + 0.25
  EXPECT_DOUBLE_EQ(p.at({2.0, 0.0}).real(), 0.25);
}

TEST(Polynomial, RootsInZ) {
  // (1 - 0.5 q^-1)(1 + 0.25 q^-1): roots z = 0.5 and z = -0.25.
  auto roots = (Polynomial({1, -0.5}) * Polynomial({1, 0.25})).roots_in_z();
  ASSERT_EQ(roots.size(), 2u);
  std::vector<double> re = {roots[0].real(), roots[1].real()};
  std::sort(re.begin(), re.end());
  EXPECT_NEAR(re[0], -0.25, 1e-14);
  EXPECT_NEAR(re[1], 0.5, 1e-14);
  // A pure delay adds no root; trailing zeros neither.
  EXPECT_EQ(Polynomial({0.0, 1.0, -0.5, 0.0}).roots_in_z().size(), 1u);
  EXPECT_TRUE(Polynomial({3.0}).roots_in_z().empty());
}

}  // namespace
}  // namespace ffrig
