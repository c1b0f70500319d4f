// The multi-axis stage's matrices: determinants and adjugates by hand, (Cfb + Cff) G = I and
// Cff(theta0) P = I in the frequency domain, the structure of theta.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <complex>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_stage.hpp"
#include "mimo_setup.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

using C = std::complex<double>;

// G(z) of a row-major matrix of transfer functions at one point.
Eigen::MatrixXcd at(const std::vector<TransferFunction>& m, std::size_t n, C z) {
  Eigen::MatrixXcd out(n, n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = m[i * n + j].at(z);
  return out;
}

Eigen::MatrixXcd at(const std::vector<Polynomial>& m, std::size_t n, C z) {
  Eigen::MatrixXcd out(n, n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          m[i * n + j].empty() ? C(0.0) : m[i * n + j].at(z);
  return out;
}

const C kPoints[] = {C(0.9, 0.3), C(-0.5, 0.8), C(0.999, 0.01), C(1.3, -0.2)};

TEST(MimoStage, TwoByTwoDeterminantAndAdjugateByHand) {
  // Q = [[1 + q^-1, 2], [3 q^-1, 4 - q^-1]]: det = (1 + q^-1)(4 - q^-1) - 6 q^-1
  // = 4 - 3 q^-1 - q^-2; adj = [[4 - q^-1, -2], [-3 q^-1, 1 + q^-1]].
  const std::vector<Polynomial> q = {Polynomial({1.0, 1.0}), Polynomial({2.0}),
                                     Polynomial({0.0, 3.0}), Polynomial({4.0, -1.0})};
  EXPECT_EQ(determinant(q, 2).trimmed(), Polynomial({4.0, -3.0, -1.0}));
  const std::vector<Polynomial> adj = adjugate(q, 2);
  EXPECT_EQ(adj[0].trimmed(), Polynomial({4.0, -1.0}));
  EXPECT_EQ(adj[1].trimmed(), Polynomial({-2.0}));
  EXPECT_EQ(adj[2].trimmed(), Polynomial({0.0, -3.0}));
  EXPECT_EQ(adj[3].trimmed(), Polynomial({1.0, 1.0}));
}

TEST(MimoStage, ThreeByThreeDeterminantAndAdjugateMatchTheComplexMatrix) {
  std::vector<Polynomial> q(9);
  for (std::size_t i = 0; i < 9; ++i)
    q[i] = Polynomial({0.3 * static_cast<double>(i) - 1.0, 0.1 * static_cast<double>(i % 4),
                       i % 2 ? 0.5 : -0.25});
  q[5] = Polynomial();  // an absent entry
  const Polynomial det = determinant(q, 3);
  const std::vector<Polynomial> adj = adjugate(q, 3);
  for (C z : kPoints) {
    const Eigen::MatrixXcd m = at(q, 3, z);
    EXPECT_LT(std::abs(det.at(z) - m.determinant()), 1e-12 * std::abs(m.determinant()) + 1e-13);
    const Eigen::MatrixXcd identity = m * at(adj, 3, z) / det.at(z);
    EXPECT_LT((identity - Eigen::MatrixXcd::Identity(3, 3)).norm(), 1e-11);
  }
}

TEST(MimoStage, LoopFilterInvertsCfbPlusCffAndTheExactStageInvertsCff) {
  const test::HDrive h = test::hdrive();
  const std::size_t n = 2;
  for (const Eigen::VectorXd& theta : {h.theta_init, h.theta0}) {
    const std::vector<TransferFunction> g = mimo_inverse_loop_filter(h.model, theta);
    const std::vector<Polynomial> f = h.model.cff.polynomials(theta);
    // Away from z = 1: there det(Q)'s clustered roots, rounded in its coefficients, make the
    // per-entry form inaccurate (which is why the estimator does not filter with it,
    // mimo_loop_inverse.hpp).
    for (C z : {kPoints[0], kPoints[1], kPoints[3]}) {
      const Eigen::MatrixXcd m = at(h.model.feedback, n, z) + at(f, n, z), gz = at(g, n, z);
      EXPECT_LT((m * gz - Eigen::MatrixXcd::Identity(2, 2)).norm(), 1e-8 * m.norm() * gz.norm());
    }
  }
  // theta_init has no coupling: G is diagonal, the SISO loop filter of each axis.
  const std::vector<TransferFunction> g0 = mimo_inverse_loop_filter(h.model, h.theta_init);
  EXPECT_TRUE(is_zero(g0[1]) && is_zero(g0[2]));
  const std::vector<Polynomial> f0 = h.model.cff.polynomials(h.theta0);
  for (C z : kPoints) {
    const Eigen::MatrixXcd fz = at(f0, n, z), pz = at(*h.model.true_plant, n, z);
    EXPECT_LT((fz * pz - Eigen::MatrixXcd::Identity(2, 2)).norm(), 1e-7 * fz.norm() * pz.norm());
  }
}

TEST(MimoStage, StructureOrdersThetaAndRefusesBadEntries) {
  const test::HDrive h = test::hdrive();
  const std::vector<std::string> names = h.model.cff.names(h.model.axis_names);
  const std::vector<std::string> expected = {"v[x,x]", "a[x,x]", "a[x,y]",
                                             "a[y,x]", "v[y,y]", "a[y,y]"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(h.model.cff.find(1, 0), 2);
  EXPECT_EQ(h.model.cff.offset(3), 4u);
  const Basis a({difference_basis("a", 2, 5e-4)});
  EXPECT_THROW(CffStructure(2, {{0, 2, a}}), ConfigError);
  EXPECT_THROW(CffStructure(2, {{0, 0, a}, {0, 0, a}}), ConfigError);
  EXPECT_THROW(CffStructure(2, {}), ConfigError);
  const Basis rational({difference_basis("a", 2, 5e-4)}, {denominator_difference("d", 1, 5e-4)});
  // A rational entry is taken: its theta is [theta_b; theta_a], its Cff B/A.
  const CffStructure with_rational(2, {{0, 0, rational}, {1, 1, a}});
  EXPECT_TRUE(with_rational.rational());
  EXPECT_EQ(with_rational.size(), 3u);
  EXPECT_EQ(with_rational.offset(1), 2u);
  EXPECT_THROW(with_rational.polynomials(Eigen::Vector3d(1.0, 0.0, 1.0)), ConfigError);
  const std::vector<TransferFunction> f =
      with_rational.transfer_functions(Eigen::Vector3d(1.0, 1e-4, 2.0));
  EXPECT_EQ(f[0].den(), rational.denominator_polynomial(Eigen::Vector2d(1.0, 1e-4)));
  EXPECT_TRUE(is_zero(f[1]));
}

}  // namespace
}  // namespace ffrig
