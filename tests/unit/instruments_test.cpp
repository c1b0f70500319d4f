// The signals the estimators are built from (instruments.hpp): psi_i x and psi_i (g x) by hand,
// the lagged instruments' layout, and the refusals.
#include "ffrig/instruments.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

// psi_p = 1 - q^-1 and psi_q = 0.5 + 2 q^-2: small integers, so every value below is exact.
Basis two_functions() {
  return Basis({{"p", Polynomial({1.0, -1.0})}, {"q", Polynomial({0.5, 0.0, 2.0})}});
}

TEST(Instruments, BasisAppliedIsEachPsiOnTheSignalByHand) {
  const std::vector<double> x = {1.0, 2.0, 4.0, 8.0};
  const Eigen::MatrixXd z = basis_applied(two_functions(), x);
  ASSERT_EQ(z.rows(), 4);
  ASSERT_EQ(z.cols(), 2);
  // p: x(k) - x(k - 1), zero before the start.
  EXPECT_EQ(z.col(0), Eigen::Vector4d(1.0, 1.0, 2.0, 4.0));
  // q: 0.5 x(k) + 2 x(k - 2).
  EXPECT_EQ(z.col(1), Eigen::Vector4d(0.5, 1.0, 2.0 + 2.0, 4.0 + 4.0));
  // The buffer form gives the same and keeps a buffer of the right size.
  Eigen::MatrixXd out(4, 2);
  const double* before = out.data();
  basis_applied_into(two_functions(), x.data(), x.size(), out);
  EXPECT_EQ(out, z);
  EXPECT_EQ(out.data(), before);
}

TEST(Instruments, BasisFilteredAppliesTheFilterOnceThenEachPsi) {
  // g = 1 / (1 - 0.5 q^-1) on an impulse: g x = 0.5^k; then psi_p: 1, -0.5, -0.25, -0.125.
  const TransferFunction g(Polynomial({1.0}), Polynomial({1.0, -0.5}));
  const Eigen::MatrixXd z = basis_filtered(two_functions(), g, test::impulse(4));
  EXPECT_EQ(z.col(0), Eigen::Vector4d(1.0, -0.5, -0.25, -0.125));
  // psi_q: 0.5 * 0.5^k + 2 * 0.5^(k - 2): 0.5, 0.25, 0.125 + 2, 0.0625 + 1.
  EXPECT_EQ(z.col(1), Eigen::Vector4d(0.5, 0.25, 2.125, 1.0625));
}

TEST(Instruments, LagsAppendDelayedCopiesOfEveryColumn) {
  Eigen::MatrixXd z(3, 2);
  z << 1, 10, 2, 20, 3, 30;
  const Eigen::MatrixXd l = with_lags(z, 2);
  Eigen::MatrixXd want(3, 6);  // [z, z delayed once, z delayed twice], zero before the start
  want << 1, 10, 0, 0, 0, 0,   //
      2, 20, 1, 10, 0, 0,      //
      3, 30, 2, 20, 1, 10;
  EXPECT_EQ(l, want);
  EXPECT_EQ(with_lags(z, 0), z);
  // More lags than samples: the copies that start after the end are zero.
  EXPECT_EQ(with_lags(z, 4).rightCols(4), Eigen::MatrixXd::Zero(3, 4));
  EXPECT_THROW(with_lags(z, -1), ConfigError);
}

TEST(Instruments, TheProcessSensitivityNeedsTheTruePlant) {
  LoopModel model;
  model.feedback = TransferFunction(Polynomial({2.0}), Polynomial({1.0}));
  model.basis = two_functions();
  EXPECT_THROW(process_sensitivity(model), ConfigError);
  // With P = 1 and Cfb = 2: S P = P / (1 + P Cfb) = 1 / 3, a static gain.
  model.true_plant = TransferFunction(Polynomial({1.0}), Polynomial({1.0}));
  const std::vector<double> h = filter_signal(process_sensitivity(model), test::impulse(3));
  EXPECT_NEAR(h[0], 1.0 / 3.0, 1e-15);
  EXPECT_EQ(h[1], 0.0);
  EXPECT_EQ(h[2], 0.0);
}

}  // namespace
}  // namespace ffrig
