// Issue 26's "Done when": the multi-axis study's 95 % intervals cover theta0 at every update, for
// every parameter (the coupling entries included), at m = 1000 realizations: the study engine
// (mimo_study.hpp) on the coupled H-drive of tests/unit/mimo_setup.hpp, the first update from
// theta_init (no coupling: G diagonal) and the next ones from the coupled loop near theta0.
//
// The tolerance. A coverage is the fraction of m realizations whose interval holds theta0; if
// the intervals are calibrated it is Binomial(m, 0.95) / m, of standard error
// sqrt(0.95 * 0.05 / m) = 0.00689 at m = 1000. The band [0.925, 0.975] is 0.025 =
// 3.63 standard errors either side, a two-sided false alarm of 2.8e-4 per coverage; over the
// cases below (methods x updates x parameters) the family-wise rate is at most cases x 2.8e-4
// (Bonferroni: the coverages share realizations, which only makes it smaller), 0.010 for the 36
// here. The test asserts that band, and computes that family-wise rate (at most 0.02), so that
// the band is a sampling tolerance and not a tuned one. Label slow, its own binary; its cost is
// in docs/multi-axis.md ("The coverage of the example at m = 1000").
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "ffrig/study/mimo_study.hpp"
#include "mimo_study_setup.hpp"

namespace ffrig::study {
namespace {

constexpr int kRealizations = 1000;
constexpr int kUpdates = 2;

TEST(MimoStudyCoverage, EveryUpdateOfEveryEntryCoversAtMOf1000) {
  const MimoStudySetup s = study_setup(test::hdrive());
  StudySettings st;
  // m2 spends two tasks per update and has no Table I; ls is biased (its intervals are not
  // meant to cover). The three instruments with a theory, at the cost the CI allows.
  st.methods = {Method::kMethod1, Method::kProposed, Method::kOptimal};
  st.realization_end = kRealizations;
  st.iterations = kUpdates;
  const auto rows = run_mimo_study(s, st);
  const MimoStudySummary summary = summarize_mimo(s, st, rows);
  const auto& names = summary.summary.names;
  const int cases = static_cast<int>(st.methods.size()) * kUpdates * static_cast<int>(names.size());
  const double se = std::sqrt(0.95 * 0.05 / kRealizations);
  const double family_alarm = cases * std::erfc(0.025 / se / std::sqrt(2.0));
  ASSERT_LE(family_alarm, 0.02) << "the band is narrower than a sampling tolerance";
  for (const MethodStats& ms : summary.summary.methods)
    for (const IterationStats& it : ms.iterations) {
      if (it.updates == 0) continue;
      std::cout << method_name(ms.method) << " update " << it.updates << ": coverage "
                << it.coverage.transpose() << "\n";
      EXPECT_EQ(it.failures, 0u) << method_name(ms.method) << " update " << it.updates;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const double c = it.coverage[static_cast<Eigen::Index>(i)];
        EXPECT_GE(c, 0.925) << method_name(ms.method) << " update " << it.updates << " "
                            << names[i];
        EXPECT_LE(c, 0.975) << method_name(ms.method) << " update " << it.updates << " "
                            << names[i];
      }
    }
}

}  // namespace
}  // namespace ffrig::study
