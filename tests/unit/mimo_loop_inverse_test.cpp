// (Cfb + Cff)^-1 of a multi-axis loop, solved sample by sample (core/src/mimo_loop_inverse.hpp):
// M applied to M^-1 x gives x back, for M and its transpose, on a coupled 2- and 3-axis loop;
// a diagonal M is the SISO loop filter bit for bit.
#include <gtest/gtest.h>

#include "ffrig/filter.hpp"
#include "ffrig/instruments.hpp"
#include "mimo_loop_inverse.hpp"
#include "mimo_setup.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

using Signals = std::vector<std::vector<double>>;

// (M w)_a = sum_b M_ab w_b with M = Cfb + Cff(theta), each entry filtered in long double.
Signals times_m(const MimoLoopModel& m, const Eigen::VectorXd& theta, const Signals& w,
                bool transposed) {
  const std::size_t n = m.axes(), N = w[0].size();
  const std::vector<Polynomial> f = m.cff.polynomials(theta);
  Signals out(n, std::vector<double>(N, 0.0));
  std::vector<double> y;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const std::size_t i = transposed ? b * n + a : a * n + b;
      const TransferFunction& c = m.feedback[i];
      for (const TransferFunction& t :
           {c, f[i].empty() ? zero_transfer_function() : TransferFunction::fir(f[i])}) {
        if (is_zero(t)) continue;
        filter_signal_extended_into(t, w[b], y);
        for (std::size_t k = 0; k < N; ++k) out[a][k] += y[k];
      }
    }
  return out;
}

void expect_inverse(const MimoLoopModel& m, const Eigen::VectorXd& theta) {
  const std::size_t n = m.axes(), N = 2000;
  Signals x(n);
  for (std::size_t a = 0; a < n; ++a) x[a] = test::noise(N, 40 + a);
  for (bool transposed : {false, true}) {
    const internal::LoopInverse g(m, theta, transposed);
    EXPECT_FALSE(g.diagonal());
    Signals w;
    g.apply(x, w);
    const Signals back = times_m(m, theta, w, transposed);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t k = 0; k < N; ++k)
        ASSERT_NEAR(back[a][k], x[a][k], 1e-8) << "axis " << a << " k " << k;
  }
}

TEST(MimoLoopInverse, UndoesTheCoupledLoopAndItsTranspose) {
  const test::HDrive h = test::hdrive();
  expect_inverse(h.model, h.theta0);
  expect_inverse(h.model, 0.8 * h.theta0);
}

TEST(MimoLoopInverse, UndoesAThreeAxisLoop) {
  const test::HDrive s = test::three_axis();
  expect_inverse(s.model, s.theta0);
}

TEST(MimoLoopInverse, DiagonalLoopIsTheSisoLoopFilter) {
  const test::HDrive h = test::hdrive();
  const internal::LoopInverse g(h.model, h.theta_init);
  ASSERT_TRUE(g.diagonal());
  const Signals x = {test::noise(1500, 1), test::noise(1500, 2)};
  Signals w;
  g.apply(x, w);
  for (std::size_t a = 0; a < 2; ++a) {
    LoopModel siso{h.model.feedback[a * 3], h.model.cff.entries()[a == 0 ? 0 : 3].basis, {}};
    std::vector<double> expected;
    filter_signal_delta_into(
        inverse_loop_filter(siso, h.model.cff.entry_theta(h.theta_init, a == 0 ? 0 : 3)), x[a],
        expected);
    EXPECT_TRUE(test::same_bits(w[a].data(), expected.data(), expected.size())) << "axis " << a;
  }
}

}  // namespace
}  // namespace ffrig
