#include "ffrig/filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "ffrig/errors.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

TEST(Filter, FirstOrderImpulseResponseByHand) {
  // 1 / (1 - 0.5 q^-1): h(k) = 0.5^k.
  const auto h = filter_signal(TransferFunction(Polynomial({1.0}), Polynomial({1.0, -0.5})),
                               test::impulse(20));
  for (std::size_t k = 0; k < h.size(); ++k) EXPECT_EQ(h[k], std::ldexp(1.0, -static_cast<int>(k)));
}

TEST(Filter, SecondOrderImpulseResponseByHand) {
  // (1 + q^-1) / (1 - 0.5 q^-1 + 0.25 q^-2): h0 = 1, h1 = 1.5, h2 = 0.75 - 0.25 = 0.5,
  // h3 = 0.25 - 0.375 = -0.125.
  const auto h = filter_signal(
      TransferFunction(Polynomial({1.0, 1.0}), Polynomial({1.0, -0.5, 0.25})), test::impulse(4));
  EXPECT_EQ(h, (std::vector<double>{1.0, 1.5, 0.5, -0.125}));
}

TEST(Filter, FirIsConvolution) {
  const Polynomial p({0.5, -1.0, 2.0, 0.25});
  const auto x = test::noise(300, 7);
  const auto y = filter_signal(TransferFunction::fir(p), x);
  const auto expected = test::convolve(p.coefficients(), x, x.size());
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(y[k], expected[k], 1e-13);
}

TEST(Filter, StepperEqualsWholeSignalFilteringBitForBit) {
  const TransferFunction g(Polynomial({0.0, 7.444e4, -1.47e5, 7.259e4}),
                           Polynomial({1.0, -2.736, 2.49, -0.7537}));
  const auto x = test::noise(5000, 11);
  const auto whole = filter_signal(g, x);
  Filter f(g);
  std::vector<double> stepped(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) stepped[k] = f.step(x[k]);
  EXPECT_EQ(std::memcmp(whole.data(), stepped.data(), x.size() * sizeof(double)), 0);
}

TEST(Filter, DeltaRealisationMatchesTheShiftForm) {
  // A well-conditioned filter: the delta-operator and the extended shift realisations agree to
  // rounding; FIR and static gains too.
  const TransferFunction g(Polynomial({0.0, 7.444e4, -1.47e5, 7.259e4}),
                           Polynomial({1.0, -2.736, 2.49, -0.7537}));
  const auto x = test::noise(3000, 5);
  for (const TransferFunction& h : {g, TransferFunction::fir(Polynomial({0.5, -1.0, 2.0})),
                                    TransferFunction(Polynomial({2.0}), Polynomial({4.0}))}) {
    const auto ref = filter_signal_extended(h, x);
    std::vector<double> d;
    filter_signal_delta_into(h, x, d);
    ASSERT_EQ(d.size(), ref.size());
    double scale = 0.0;
    for (double v : ref) scale = std::max(scale, std::abs(v));
    for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(d[k], ref[k], 1e-11 * scale) << k;
  }
}

TEST(Filter, PeekIsTheNextOutputOfAStrictlyProperFilter) {
  const TransferFunction g(Polynomial({0.0, 1.0, 0.5}), Polynomial({1.0, -0.9}));
  Filter f(g);
  const auto x = test::noise(100, 3);
  for (double v : x) {
    const double predicted = f.peek();
    EXPECT_EQ(predicted, f.step(v));
  }
}

TEST(Filter, ResetReturnsToRest) {
  const TransferFunction g(Polynomial({1.0}), Polynomial({1.0, -0.9}));
  Filter f(g);
  for (int i = 0; i < 10; ++i) f.step(1.0);
  f.reset();
  EXPECT_EQ(f.step(1.0), 1.0);
}

TEST(Filter, FirNumeratorCanBeReplacedInPlace) {
  Filter f(TransferFunction::fir(Polynomial({1.0, 0.0, 0.0})));
  f.set_fir_numerator(Polynomial({0.0, 2.0}));
  EXPECT_EQ(f.step(1.0), 0.0);
  EXPECT_EQ(f.step(0.0), 2.0);
  EXPECT_THROW(f.set_fir_numerator(Polynomial({1, 2, 3, 4})), ConfigError);
  Filter iir(TransferFunction(Polynomial({1.0}), Polynomial({1.0, -0.5})));
  EXPECT_THROW(iir.set_fir_numerator(Polynomial({1.0})), ConfigError);
}

}  // namespace
}  // namespace ffrig
