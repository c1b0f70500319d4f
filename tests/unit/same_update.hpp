// Two updates the same to the bit: what the fast path and a batch lane promise against core's
// reference estimator run alone (tests/unit/fastpath_test.cpp, estimator_test.cpp).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstring>
#include <string>

#include "ffrig/estimator.hpp"

namespace ffrig::test {

inline bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every field of `got` is `want`'s, the numbers bit for bit; `what` names the case.
inline void expect_same_update(const Update& got, const Update& want, const std::string& what) {
  EXPECT_EQ(got.method, want.method) << what;
  EXPECT_TRUE(same_bits(got.theta_next, want.theta_next)) << what;
  EXPECT_TRUE(same_bits(got.delta, want.delta)) << what;
  EXPECT_TRUE(same_bits(got.covariance, want.covariance)) << what;
  EXPECT_TRUE(same_bits(got.std, want.std)) << what;
  EXPECT_TRUE(same_bits(got.condition_number, want.condition_number)) << what;
  EXPECT_TRUE(same_bits(got.residual_rms, want.residual_rms)) << what;
  EXPECT_TRUE(same_bits(got.lambda_hat, want.lambda_hat)) << what;
  EXPECT_EQ(got.bootstrap_steps, want.bootstrap_steps) << what;
  EXPECT_EQ(got.bootstrap_converged, want.bootstrap_converged) << what;
  EXPECT_EQ(got.warnings, want.warnings) << what;
  EXPECT_EQ(got.task, want.task) << what;
  EXPECT_EQ(got.second_task, want.second_task) << what;
}

}  // namespace ffrig::test
