// The noise generator: seeded streams repeat, and the normal deviates have the moments and the
// tails of N(0, 1) (the ziggurat's blocks, wedges and tail all contribute).
#include <gtest/gtest.h>

#include <vector>

#include <cmath>

#include "ffrig/random.hpp"

namespace ffrig {
namespace {

TEST(Random, SameSeedSameStream) {
  GaussianSource a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
  a.reseed(7);
  b.reseed(7);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
}

TEST(Random, FillGivesTheDeviatesOfNext) {
  // 200000 deviates take the tail and wedge paths (~1.2% of draws) a few thousand times, so
  // the hand-over of the state around the slow path is exercised.
  GaussianSource a(42), b(42);
  std::vector<double> filled(200000);
  a.fill(filled.data(), filled.size());
  for (std::size_t k = 0; k < filled.size(); ++k) ASSERT_EQ(filled[k], b.next()) << "deviate " << k;
  EXPECT_EQ(a.next(), b.next());  // and the stream goes on in step
}

TEST(Random, NormalMomentsAndTails) {
  GaussianSource g(stream_seed(1, 2, 3));
  const int n = 2000000;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  long beyond1 = 0, beyond2 = 0, beyond_r = 0, beyond4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = g.next();
    ASSERT_TRUE(std::isfinite(x));
    s1 += x;
    s2 += x * x;
    s3 += x * x * x;
    s4 += x * x * x * x;
    const double a = std::fabs(x);
    beyond1 += a > 1.0;
    beyond2 += a > 2.0;
    beyond_r += a > 3.442619855899;
    beyond4 += a > 4.0;
  }
  const double mean = s1 / n, var = s2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / n));
  EXPECT_NEAR(s3 / n, 0.0, 5.0 * std::sqrt(15.0 / n));
  EXPECT_NEAR(s4 / n, 3.0, 5.0 * std::sqrt(96.0 / n));
  // P(|x| > t) of N(0, 1), within 5 binomial standard deviations.
  auto check = [&](long count, double p) {
    EXPECT_NEAR(static_cast<double>(count) / n, p, 5.0 * std::sqrt(p * (1 - p) / n)) << p;
  };
  check(beyond1, 0.31731050786291415);
  check(beyond2, 0.045500263896358417);
  check(beyond_r, std::erfc(3.442619855899 / std::sqrt(2.0)));
  check(beyond4, 6.3342483666239957e-05);
}

}  // namespace
}  // namespace ffrig
