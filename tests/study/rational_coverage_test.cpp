// Issue 25's study check on examples/two_mass/stage.toml (its N = 6000, its theta_init, its
// limits): at m = 1000 realizations the data-based 95 % interval of every updated parameter
// covers theta0 at 0.95, and the Monte Carlo std matches the rational Table I, at every update,
// for each method that applies, over the applied updates (the summary's own statistics,
// IterationStats::applied):
//   opt, prop, m2: coverage and Table I at every update (m2's with its second task's instrument
//   noise, rational_theory.cpp);  m1: coverage at every update, Table I at its first (all
//   realizations from theta_init; phi_r the loop's own noise-free regressor,
//   TheoryPoint::noise_free_task) and n/a with its reason after it (the iterates are scattered
//   ~1000 times opt's spread: iterates_spread_note in study/src/statistics.cpp);  ls: biased (as in
//   the paper), not checked. Every update either has Table I or says why not.
// Cost: the study's simulated loop (a rational basis is not affine in theta). The whole study on
// the example (5 methods, 10 updates, m = 1000) took 88 s of CPU (user) here; this test runs 20
// of its 60 tasks a realization (m2's 8, prop's, opt's and m1's 4) and Table I at 20 iterates
// per update and method: 88 s user measured, 710 s wall on the shared machine at load 16
// (label slow, its own binary). 4 updates, not the study's default 10: the
// first two are from theta_init, the next two from the converged loop, which the later updates
// repeat (docs/rational.md shows all 10 of the full study).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "ffrig/config_file.hpp"
#include "ffrig/study/monte_carlo.hpp"
#include "ffrig/study/statistics.hpp"
#include "normal_quantile.hpp"

namespace ffrig::study {
namespace {

constexpr int kRealizations = 1000;
constexpr int kUpdates = 4;

TEST(RationalStudyOnTheExample, CoverageAndTableIAtEveryUpdate) {
  const RigConfig rig =
      load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/examples/two_mass/stage.toml");
  ASSERT_TRUE(rig.basis.rational());
  StudySettings s;
  s.methods = {Method::kMethod2, Method::kProposed, Method::kOptimal, Method::kMethod1};
  s.realization_end = kRealizations;
  s.iterations = kUpdates;
  s.loop = LoopSource::kSimulated;
  s.diagnose = 0;
  const std::vector<ThetaRow> rows = run_study(rig, s);
  const StudySummary summary = summarize(rig, s, rows);
  const auto n = static_cast<Eigen::Index>(rig.basis.size());
  const std::vector<std::string> names = rig.basis.names();
  // Coverage: a realization's interval covers theta0 with p = 0.95, independently across
  // realizations, so the count is binomial: sd of the fraction sqrt(p (1 - p) / m), 0.0069 at
  // m = 1000 (m: the realizations whose update was applied, >= 940 here for m2, prop and opt)
  // and 0.0081 at m1's smallest m, 720. The band [0.925, 0.975] is then +-3.6 sd (a
  // two-sided tail of 3.2e-4 per case) for the 3 x 5 x 4 = 60 cases of m2, prop and opt, and
  // >= +-3.1 sd (2.1e-3 per case) for m1's 5 x 4 = 20: over all 80 (Bonferroni) a correct
  // covariance fails it with probability <= 0.02 + 0.04. The band is checked as it stands, with
  // the sd at the actual m beside it.
  // MC std / theory: (m - 1) s^2 / sigma^2 is chi^2(m - 1), so s / sigma has relative sd
  // 1 / sqrt(2 (m - 1)) (0.0224 at m = 1000, m the applied updates of that case). The z below is
  // Bonferroni's over every case that has a Table I (method x entry x update) at family-wise
  // 0.01: a correct Table I fails the check with probability <= 0.01.
  std::size_t with_theory = 0;
  for (const MethodStats& ms : summary.methods)
    for (int k = 1; k <= kUpdates; ++k)
      if (ms.iterations[static_cast<std::size_t>(k)].theory_std) with_theory += std::size_t(n);
  const double z = test::two_sided_z(0.01 / static_cast<double>(with_theory));
  // m2, prop and opt at 4 updates and m1 at its first: 65 cases, z = 3.79.
  EXPECT_GE(with_theory, 65u) << "Table I went missing";
  for (const MethodStats& ms : summary.methods) {
    const char* method = method_name(ms.method);
    const bool m1 = ms.method == Method::kMethod1;
    for (int k = 1; k <= kUpdates; ++k) {
      std::size_t applied = 0;
      for (const ThetaRow& r : rows)
        applied += r.method == ms.method && r.iteration == k && !r.failed;
      const IterationStats& it = ms.iterations[static_cast<std::size_t>(k)];
      // The summary's statistics run over the applied updates, as its note says.
      ASSERT_EQ(it.applied, applied) << method << " update " << k;
      const double m = static_cast<double>(applied);
      // m1's far estimates are refused by the guard (A(theta) or (Cfb + Cff(theta))^-1 unstable):
      // 697 of 1000 applied at update 4 measured.
      ASSERT_GE(m, (m1 ? 0.6 : 0.9) * kRealizations)
          << method << " update " << k << ": too many refused";
      // m1 has Table I at its first update only; m2, prop and opt at every one.
      if (!m1 || k == 1) {
        EXPECT_TRUE(it.theory_std.has_value())
            << method << " update " << k << ": " << it.theory_note;
      }
      if (!it.theory_std) {
        EXPECT_EQ(it.theory_note.rfind("n/a: ", 0), 0u)
            << method << " update " << k << ": no Table I and no reason";
      }
      if (m1 && k > 1) {
        EXPECT_NE(it.theory_note.find("scattered iterates"), std::string::npos) << it.theory_note;
      }
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::string what = std::string(method) + " theta_" + names[std::size_t(i)] +
                                 " update " + std::to_string(k);
        const double coverage = it.coverage[i];
        EXPECT_GE(coverage, 0.925) << what << " (binomial sd " << std::sqrt(0.95 * 0.05 / m) << ")";
        EXPECT_LE(coverage, 0.975) << what << " (binomial sd " << std::sqrt(0.95 * 0.05 / m) << ")";
        if (!it.theory_std) continue;  // m1 after its first update (above)
        const double ratio = it.std[i] / (*it.theory_std)[i];
        std::printf("%s: MC std / Table I %.4f (m = %.0f)\n", what.c_str(), ratio, m);
        EXPECT_NEAR(ratio, 1.0, z / std::sqrt(2.0 * (m - 1.0))) << what;
      }
    }
  }
}

}  // namespace
}  // namespace ffrig::study
