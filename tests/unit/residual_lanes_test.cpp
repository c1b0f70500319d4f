// The covariance's residual filter in one pass (residual_lanes.hpp) against its two steps (g on
// the reversed copy, filter_signals_delta; then x + Psi(g x) w, basis_combination_fast_into),
// bit for bit: every filter order, every lane count of the SIMD groups, lengths shorter than
// the FIRs, and the bases and filters the lanes hand to the two steps themselves.
#include "ffrig/residual_lanes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/filter_lanes.hpp"
#include "ffrig/fir_kernel.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

// A stable filter of the given order: real poles spread over (-0.98, 0.995), the largest next
// to z = 1 as (Cfb + Cff)^-1 has them, and a noise numerator; order 0 is a gain.
TransferFunction filter_of_order(int order, std::uint64_t seed) {
  Polynomial den({1.0});
  for (int i = 0; i < order; ++i) {
    const double pole = i == 0 ? 0.995 : 0.98 * std::cos(0.7 * static_cast<double>(seed + 3 * i));
    den = den * Polynomial({1.0, -pole});
  }
  return TransferFunction(Polynomial(test::noise(static_cast<std::size_t>(order) + 1, seed)), den);
}

// The two steps of one job.
std::vector<double> two_steps(const Basis& basis, const ResidualJob& job) {
  std::vector<double> v(job.n), gv;
  for (std::size_t k = 0; k < job.n; ++k) v[k] = job.x[job.n - 1 - k];
  const TransferFunction* g[] = {job.g};
  const std::vector<double>* x[] = {&v};
  std::vector<double>* out[] = {&gv};
  filter_signals_delta(g, x, out, 1);
  std::vector<double> y(job.n);
  basis_combination_fast_into(basis, gv.data(), job.n, v.data(), job.w, y.data());
  return y;
}

// Jobs of the given orders and lengths (three a filter, as a lane's impulse and two columns),
// run in one call and each compared with its two steps.
void expect_two_steps_bits(const Basis& basis, const std::vector<int>& orders,
                           const std::vector<std::size_t>& lengths, std::uint64_t seed) {
  const std::size_t count = orders.size();
  std::vector<TransferFunction> g;
  for (std::size_t j = 0; j < count; ++j) g.push_back(filter_of_order(orders[j], seed + j / 3));
  std::vector<std::vector<double>> x(count), w(count), y(count);
  std::vector<ResidualJob> jobs(count);
  for (std::size_t j = 0; j < count; ++j) {
    x[j] = test::noise(lengths[j], seed + 100 + j);
    w[j] = test::noise(basis.size(), seed + 200 + j / 3);
    w[j][0] *= 1e-6;
    y[j].assign(lengths[j], -1.0);
    jobs[j] = {&g[3 * (j / 3)], x[j].data(), lengths[j], w[j].data(), y[j].data()};
  }
  residual_filters_reversed(basis, jobs.data(), count);
  for (std::size_t j = 0; j < count; ++j)
    EXPECT_TRUE(test::same_bits(y[j], two_steps(basis, jobs[j])))
        << "job " << j << " of " << count << ", order " << orders[3 * (j / 3)] << ", n "
        << lengths[j];
}

const Basis& paper_basis() {
  static const Basis b({difference_basis("a", 2, 5e-4), difference_basis("s", 4, 5e-4)});
  return b;
}

TEST(ResidualLanes, EveryOrderAndLaneCountIsTheTwoStepsBitForBit) {
  // 9 to 12 jobs: 8 + 4 lanes of one loop (AVX-512); 13, 17, 21: 8 at a time, then the rest.
  for (int order = 1; order <= max_delta_kernel_order(); ++order)
    for (std::size_t count : {1u, 2u, 3u, 4u, 5u, 8u, 9u, 12u, 13u, 17u, 21u}) {
      // Every third job starts a new filter: the orders of a job's group are its own.
      std::vector<int> orders(count, order);
      expect_two_steps_bits(paper_basis(), orders, std::vector<std::size_t>(count, 1003),
                            static_cast<std::uint64_t>(10 * order) + count);
    }
}

TEST(ResidualLanes, ShortSignalsMixedOrdersAndGainsAreTheTwoStepsBitForBit) {
  // Lengths around the FIRs' start-up (5 taps), 1 sample (the combination's Eigen product), a
  // gain (order 0) and an order past the kernels' (the two steps themselves), mixed in a call.
  for (std::size_t n : {1u, 2u, 3u, 4u, 5u, 6u, 17u}) {
    const std::vector<int> orders = {7, 7, 7, 0, 0, 0, 3, 3, 3, 7, 7, 7, 14, 14, 14};
    expect_two_steps_bits(paper_basis(), orders, std::vector<std::size_t>(orders.size(), n), n);
  }
  const std::vector<int> orders(12, 7);
  std::vector<std::size_t> lengths(12, 300);
  lengths[4] = lengths[5] = 299;  // another length in the middle: a group of its own
  expect_two_steps_bits(paper_basis(), orders, lengths, 77);
}

TEST(ResidualLanes, OtherBasesAreTheTwoStepsBitForBit) {
  // Three and four functions (the lanes), five, and one FIR of six taps (the two steps).
  std::vector<BasisFunction> f = {difference_basis("v", 1, 5e-4), difference_basis("a", 2, 5e-4),
                                  difference_basis("s", 4, 5e-4)};
  const Basis three(f);
  f.push_back({"c", Polynomial(test::noise(3, 5))});
  const Basis four(f);
  f.push_back({"d", Polynomial(test::noise(2, 6))});
  const Basis five(f);
  const Basis six_taps({difference_basis("a", 2, 5e-4), difference_basis("p", 5, 5e-4)});
  for (const Basis* basis : {&three, &four, &five, &six_taps}) {
    const std::vector<int> orders(12, 7);
    expect_two_steps_bits(*basis, orders, std::vector<std::size_t>(12, 1003), basis->size());
  }
}

}  // namespace
}  // namespace ffrig
