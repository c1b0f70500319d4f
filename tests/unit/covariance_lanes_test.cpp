// The covariance's sums in lanes (covariance_lanes.hpp) against core's plain ones
// (sandwich_covariance's impulse_energy and Eigen's R^T R): the same bits, lane by lane.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "ffrig/covariance_lanes.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/sandwich_sums.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

Eigen::MatrixXd noise_matrix(std::size_t n, Eigen::Index cols, unsigned seed) {
  Eigen::MatrixXd r(static_cast<Eigen::Index>(n), cols);
  for (Eigen::Index c = 0; c < cols; ++c) {
    const std::vector<double> v = test::noise(n, seed + static_cast<unsigned>(c));
    for (std::size_t k = 0; k < n; ++k) r(static_cast<Eigen::Index>(k), c) = v[k] * (1.0 + 1e3 * c);
  }
  return r;
}

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         test::same_bits(a.data(), b.data(), static_cast<std::size_t>(a.size()));
}

// Lengths around Eigen's coefficient-based threshold, short and long tails, one far past any
// gemm block (several blocks of the samples), and batches of 1 to 9 (idle lanes, two groups).
const std::size_t kLengths[] = {0, 1, 5, 19, 31, 32, 33, 47, 48, 1001, 6000, 100003};

TEST(CovarianceLanes, GramMatricesAreEigensProductBitForBit) {
  for (std::size_t n : kLengths)
    for (std::size_t count : {1u, 3u, 4u, 5u, 9u}) {
      std::vector<Eigen::MatrixXd> r, out(count);
      std::vector<const Eigen::MatrixXd*> rp;
      std::vector<Eigen::MatrixXd*> op;
      for (std::size_t i = 0; i < count; ++i) {
        // Mostly two columns (the lanes), one of three (Eigen's own), one of another length.
        const Eigen::Index cols = i == 2 ? 3 : 2;
        const std::size_t len = i == 4 ? n + 7 : n;
        r.push_back(noise_matrix(len, cols, static_cast<unsigned>(100 * n + i)));
      }
      for (std::size_t i = 0; i < count; ++i) {
        rp.push_back(&r[i]);
        op.push_back(&out[i]);
      }
      gram_matrices(rp.data(), count, op.data());
      for (std::size_t i = 0; i < count; ++i) {
        const Eigen::MatrixXd ref = r[i].transpose() * r[i];  // as sandwich_covariance forms it
        EXPECT_TRUE(same(out[i], ref)) << "n " << n << " lane " << i << " of " << count;
      }
    }
}

TEST(CovarianceLanes, ImpulseEnergiesAreCoresBitForBit) {
  for (std::size_t n : kLengths)
    for (std::size_t count : {1u, 4u, 6u}) {
      std::vector<std::vector<double>> h;
      std::vector<const std::vector<double>*> hp;
      for (std::size_t i = 0; i < count; ++i)
        h.push_back(test::noise(i == 1 ? n + 3 : n, static_cast<unsigned>(7 * n + i)));
      for (const auto& v : h) hp.push_back(&v);
      std::vector<double> out(count);
      impulse_energies(hp.data(), count, out.data());
      for (std::size_t i = 0; i < count; ++i) {
        const double ref = impulse_energy(h[i]);
        EXPECT_EQ(std::memcmp(&out[i], &ref, sizeof ref), 0) << "n " << n << " lane " << i;
      }
    }
}

TEST(CovarianceLanes, SandwichFromTheSumsIsSandwichCovariance) {
  const std::size_t n = 2000;
  const Eigen::MatrixXd r = noise_matrix(n, 2, 5);
  const std::vector<double> h = test::noise(n, 9);
  Eigen::MatrixXd gain(2, 2);
  gain << 1.5, -0.25, 0.125, 3.0;
  double l2_ref = 0.0, l2 = 0.0;
  const Eigen::MatrixXd ref = sandwich_covariance(gain, r, h, 0.7, &l2_ref);
  const Eigen::MatrixXd fast =
      sandwich_from_sums(gain, r.transpose() * r, 0.7, impulse_energy(h), &l2);
  EXPECT_TRUE(same(ref, fast));
  EXPECT_EQ(std::memcmp(&l2, &l2_ref, sizeof l2), 0);
}

}  // namespace
}  // namespace ffrig
