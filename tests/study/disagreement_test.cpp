// Instruments that disagree beyond their intervals over the realizations (disagreement.hpp):
// synthetic rows whose disagreeing count is chosen, against the binomial bound
// alpha m + 3 sqrt(alpha (1 - alpha) m) by hand.
#include "ffrig/study/disagreement.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace ffrig::study {
namespace {

// m realizations of ls, m1 and prop at the last iteration (2); m1 and prop equal but in the
// first `apart` realizations, where prop's theta_s is 10 combined stds away from m1's.
std::vector<ThetaRow> rows(std::size_t m, std::size_t apart) {
  std::vector<ThetaRow> out;
  const Eigen::Vector2d std(0.1, 0.3);
  for (std::uint64_t r = 0; r < m; ++r)
    for (Method method : {Method::kLeastSquares, Method::kMethod1, Method::kProposed}) {
      ThetaRow row;
      row.method = method;
      row.realization = r;
      row.iteration = 2;
      row.theta = Eigen::Vector2d(5.0, 2.0);
      row.data_std = std;
      // ls: biased by design, far from both; it is left out of the comparison.
      if (method == Method::kLeastSquares) row.theta *= 3.0;
      if (method == Method::kProposed && r < apart) row.theta[1] += 10.0 * std::sqrt(2.0) * std[1];
      out.push_back(row);
      ThetaRow earlier = row;  // an earlier iteration far apart: only the last one counts
      earlier.iteration = 1;
      earlier.theta[0] += 100.0;
      out.push_back(earlier);
    }
  return out;
}

StudySettings settings() {
  StudySettings s;
  s.methods = {Method::kLeastSquares, Method::kMethod1, Method::kProposed};
  s.iterations = 2;
  return s;
}

const std::vector<std::string> kNames = {"a", "s"};

TEST(DisagreeingInstruments, ACountAboveTheBinomialBoundIsReportedWithItsNumbers) {
  // m = 100, alpha = 0.01: bound 1 + 3 sqrt(0.99) = 3.985; 20 disagreeing realizations.
  const auto d = disagreeing_instruments(settings(), rows(100, 20), kNames, 0.01);
  ASSERT_EQ(d.size(), 1u);  // m1-prop only: ls is not compared
  EXPECT_EQ(d[0].a, Method::kMethod1);
  EXPECT_EQ(d[0].b, Method::kProposed);
  EXPECT_EQ(d[0].iteration, 2);
  EXPECT_EQ(d[0].realizations, 100u);
  EXPECT_EQ(d[0].disagreeing, 20u);
  EXPECT_NEAR(d[0].bound, 1.0 + 3.0 * std::sqrt(0.99), 1e-12);
  EXPECT_NE(d[0].text.find("disagree beyond their 99% intervals in 20 of 100 realizations at "
                           "iteration 2 (mostly theta_s"),
            std::string::npos)
      << d[0].text;
}

TEST(DisagreeingInstruments, ACountWithinTheBoundIsNotReported) {
  // 3 of 100 <= 3.985: what agreeing instruments may show.
  EXPECT_TRUE(disagreeing_instruments(settings(), rows(100, 3), kNames, 0.01).empty());
  EXPECT_TRUE(disagreeing_instruments(settings(), rows(100, 0), kNames, 0.01).empty());
  // 4 > 3.985: reported.
  EXPECT_EQ(disagreeing_instruments(settings(), rows(100, 4), kNames, 0.01).size(), 1u);
}

TEST(DisagreeingInstruments, FailedUpdatesAndMissingStdsAreLeftOutOfTheCount) {
  std::vector<ThetaRow> r = rows(100, 20);
  // Fail prop's update in 10 of the disagreeing realizations, drop m1's std in 2 more.
  int failed = 0, no_std = 0;
  for (ThetaRow& row : r) {
    if (row.iteration != 2) continue;
    if (row.method == Method::kProposed && row.realization < 10) row.failed = true, ++failed;
    if (row.method == Method::kMethod1 && (row.realization == 10 || row.realization == 11))
      row.data_std[0] = NAN, ++no_std;
  }
  ASSERT_EQ(failed, 10);
  ASSERT_EQ(no_std, 2);
  const auto d = disagreeing_instruments(settings(), r, kNames, 0.01);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].realizations, 88u);
  EXPECT_EQ(d[0].disagreeing, 8u);
  EXPECT_NEAR(d[0].bound, 0.88 + 3.0 * std::sqrt(0.01 * 0.99 * 88.0), 1e-12);
}

}  // namespace
}  // namespace ffrig::study
