// Issue 25's study check on examples/two_mass/stage.toml (its N = 6000, its theta_init, its
// limits): at m = 1000 realizations the data-based 95 % interval of every updated parameter
// covers theta0 at 0.95, and the Monte Carlo std matches the rational Table I, at every update,
// for each method that applies, over the applied updates (the summary's own statistics,
// IterationStats::applied):
//   opt, prop, m2, m1: coverage and Table I at every update (m2's with its second task's
//   instrument noise, rational_theory.cpp; phi_r the loop's own noise-free regressor,
//   TheoryPoint::noise_free_task). m1's instrument keeps F^j (rational_estimator.cpp,
//   loop_dropped_instrument): with Psi r for both parts its iterates scattered 76-261 times opt's,
//   the guard refused up to 48 % of its updates and its Table I was n/a after the first
//   (iterates_spread_note in study/src/statistics.cpp);  ls: biased (as in the paper), not
//   checked. Every update either has Table I or says why not.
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
  // m = 1000 (m: the realizations whose update was applied, >= 900 required below; every one
  // was applied in the measured run). The band [0.925, 0.975] is then +-3.6 sd (a
  // two-sided tail of 3.2e-4 per case) at m = 1000 and +-3.4 sd (6e-4) at m = 900 for the
  // 4 x 5 x 4 = 80 cases: over all 80 (Bonferroni) a correct covariance fails it with probability
  // <= 0.05. The band is checked as it stands, with the sd at the actual m beside it.
  // MC std / theory: (m - 1) s^2 / sigma^2 is chi^2(m - 1), so s / sigma has relative sd
  // 1 / sqrt(2 (m - 1)) (0.0224 at m = 1000, m the applied updates of that case). The z below is
  // Bonferroni's over every case that has a Table I (method x entry x update) at family-wise
  // 0.01: a correct Table I fails the check with probability <= 0.01.
  std::size_t with_theory = 0;
  for (const MethodStats& ms : summary.methods)
    for (int k = 1; k <= kUpdates; ++k)
      if (ms.iterations[static_cast<std::size_t>(k)].theory_std) with_theory += std::size_t(n);
  const double z = test::two_sided_z(0.01 / static_cast<double>(with_theory));
  // m2, prop, opt and m1 at 4 updates: 80 cases, z = 3.84.
  EXPECT_GE(with_theory, 80u) << "Table I went missing";
  for (const MethodStats& ms : summary.methods) {
    const char* method = method_name(ms.method);
    for (int k = 1; k <= kUpdates; ++k) {
      std::size_t applied = 0;
      for (const ThetaRow& r : rows)
        applied += r.method == ms.method && r.iteration == k && !r.failed;
      const IterationStats& it = ms.iterations[static_cast<std::size_t>(k)];
      // The summary's statistics run over the applied updates, as its note says.
      ASSERT_EQ(it.applied, applied) << method << " update " << k;
      const double m = static_cast<double>(applied);
      // The guard refuses an estimate where A(theta) or (Cfb + Cff(theta))^-1 is unstable: none
      // of any method's here (m1 with Psi r for both parts: 303 of 1000 at update 4).
      ASSERT_GE(m, 0.9 * kRealizations) << method << " update " << k << ": too many refused";
      EXPECT_TRUE(it.theory_std.has_value()) << method << " update " << k << ": " << it.theory_note;
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::string what = std::string(method) + " theta_" + names[std::size_t(i)] +
                                 " update " + std::to_string(k);
        const double coverage = it.coverage[i];
        EXPECT_GE(coverage, 0.925) << what << " (binomial sd " << std::sqrt(0.95 * 0.05 / m) << ")";
        EXPECT_LE(coverage, 0.975) << what << " (binomial sd " << std::sqrt(0.95 * 0.05 / m) << ")";
        if (!it.theory_std) continue;  // reported above
        const double ratio = it.std[i] / (*it.theory_std)[i];
        std::printf("%s: MC std / Table I %.4f (m = %.0f)\n", what.c_str(), ratio, m);
        EXPECT_NEAR(ratio, 1.0, z / std::sqrt(2.0 * (m - 1.0))) << what;
      }
    }
  }
}

}  // namespace
}  // namespace ffrig::study
