// The fast path's delta-operator kernel in SIMD lanes (filter_lanes.hpp): every lane the scalar
// kernel bit for bit, batched signals one at a time, agreement with a long-double shift form,
// and the orders it refuses.
#include "ffrig/filter_lanes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

// Uniform numbers in [0, 1) from a seed (the same on every standard library).
struct Uniform {
  std::mt19937_64 rng;
  explicit Uniform(std::uint64_t seed) : rng(seed) {}
  double next() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
};

// A stable filter of the given order with real poles in (-0.95, 0.99) (some next to z = 1, as
// in the estimators) and a random numerator, from a seed.
TransferFunction random_stable(int order, std::uint64_t seed) {
  Uniform u(seed);
  Polynomial den({1.0});
  for (int i = 0; i < order; ++i) {
    const double pole = i % 3 == 0 ? 0.99 - 0.01 * u.next() : -0.95 + 1.9 * u.next();
    den = den * Polynomial({1.0, -pole});
  }
  std::vector<double> num(static_cast<std::size_t>(order) + 1);
  for (double& c : num) c = 2.0 * u.next() - 1.0;
  return TransferFunction(Polynomial(num), den);
}

TEST(DeltaLanes, EveryLaneIsTheScalarKernelBitForBit) {
  const std::size_t len = 1003;
  for (int order = 1; order <= max_delta_kernel_order(); ++order) {
    // 9 to 12: the 8 + 4 lanes of one loop (AVX-512); 13, 17, 21: 8 at a time, then the rest.
    for (std::size_t count : {1u, 2u, 3u, 5u, 7u, 8u, 9u, 10u, 11u, 12u, 13u, 17u, 21u}) {
      std::vector<std::vector<double>> b(count), a(count), x(count), y(count);
      std::vector<DeltaLane> lanes(count);
      for (std::size_t j = 0; j < count; ++j) {
        ASSERT_EQ(delta_coefficients(random_stable(order, 100 * order + j), b[j], a[j]), order);
        x[j] = test::noise(len, 7 * j + 1);
        y[j].assign(len, -1.0);
        lanes[j] = {b[j].data(), a[j].data(), x[j].data(), y[j].data()};
      }
      delta_filter_lanes(order, len, lanes.data(), count);
      for (std::size_t j = 0; j < count; ++j) {
        std::vector<double> alone(len);
        delta_filter(order, b[j].data(), a[j].data(), x[j].data(), alone.data(), len);
        EXPECT_EQ(std::memcmp(alone.data(), y[j].data(), len * sizeof(double)), 0)
            << "order " << order << ", lane " << j << " of " << count;
      }
    }
  }
}

TEST(DeltaLanes, BatchedSignalsEqualOneAtATime) {
  // Mixed orders and lengths in one call: each job gets filter_signal_delta_into's bits.
  std::vector<TransferFunction> g;
  std::vector<std::vector<double>> x;
  for (int i = 0; i < 11; ++i) {
    g.push_back(i == 10 ? TransferFunction::fir(Polynomial({2.0})) : random_stable(1 + i % 4, i));
    x.push_back(test::noise(i % 3 == 0 ? 500 : 777, 50 + i));
  }
  std::vector<std::vector<double>> y(g.size());
  std::vector<const TransferFunction*> gp;
  std::vector<const std::vector<double>*> xp;
  std::vector<std::vector<double>*> yp;
  for (std::size_t i = 0; i < g.size(); ++i) {
    gp.push_back(&g[i]);
    xp.push_back(&x[i]);
    yp.push_back(&y[i]);
  }
  filter_signals_delta(gp.data(), xp.data(), yp.data(), g.size());
  for (std::size_t i = 0; i < g.size(); ++i) {
    std::vector<double> alone;
    filter_signal_delta_into(g[i], x[i], alone);
    ASSERT_EQ(alone.size(), y[i].size());
    EXPECT_EQ(std::memcmp(alone.data(), y[i].data(), alone.size() * sizeof(double)), 0) << i;
  }
}

TEST(DeltaLanes, KernelAgreesWithALongDoubleShiftForm) {
  // Independent check: the shift-form difference equation a(q^-1) y = b(q^-1) x written out in
  // long double (no filter code of the library), for every order of the table, with real poles
  // in (0.2, 0.98): the low-pass filters the delta realisation is meant for.
  const std::size_t len = 2000;
  for (int order = 1; order <= max_delta_kernel_order(); ++order) {
    Uniform u(900 + order);
    Polynomial den({1.0});
    for (int i = 0; i < order; ++i) den = den * Polynomial({1.0, -(0.2 + 0.78 * u.next())});
    std::vector<double> num(static_cast<std::size_t>(order) + 1);
    for (double& c : num) c = 2.0 * u.next() - 1.0;
    const TransferFunction g(Polynomial(num), den);
    const auto x = test::noise(len, order);
    std::vector<double> b, a, y(len);
    delta_coefficients(g, b, a);
    delta_filter(order, b.data(), a.data(), x.data(), y.data(), len);
    std::vector<long double> ref(len);
    long double peak = 0;
    for (std::size_t k = 0; k < len; ++k) {
      long double acc = 0;
      for (int i = 0; i <= order && static_cast<std::size_t>(i) <= k; ++i)
        acc += static_cast<long double>(g.num()[i]) * x[k - i];
      for (int i = 1; i <= order && static_cast<std::size_t>(i) <= k; ++i)
        acc -= static_cast<long double>(g.den()[i]) * ref[k - i];
      ref[k] = acc;
      peak = std::max(peak, std::abs(acc));
    }
    long double worst = 0;
    for (std::size_t k = 0; k < len; ++k) worst = std::max(worst, std::abs(y[k] - ref[k]));
    EXPECT_LT(static_cast<double>(worst / peak), 1e-12) << "order " << order;
  }
}

TEST(DeltaLanes, RejectsOrdersBeyondTheTable) {
  double c[2] = {1.0, 0.0};
  EXPECT_THROW(delta_filter(0, c, c, c, c, 1), ConfigError);
  EXPECT_THROW(delta_filter_lanes(max_delta_kernel_order() + 1, 1, nullptr, 0), ConfigError);
}

}  // namespace
}  // namespace ffrig
