// The reduced study (m = 40, N = 6000, 3 updates) must show what the paper's Sect. VI shows, with
// tolerances from the sampling error of m realizations (not tuned to pass): a relative
// sampling error of a std of 1/sqrt(2(m-1)), of a mean std/sqrt(m), thresholds at a family-wise
// false-alarm rate of 0.1% per group of checks (Bonferroni).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ffrig/errors.hpp"

#include "ffrig/config_file.hpp"
#include "ffrig/study/monte_carlo.hpp"
#include "ffrig/study/outputs.hpp"
#include "ffrig/study/statistics.hpp"
#include "normal_quantile.hpp"

namespace ffrig::study {
namespace {

constexpr double kFamilyAlpha = 1e-3;

// The two-sided quantile of Student's t with nu degrees of freedom (Cornish-Fisher expansion;
// bias_z is a t statistic because its std is estimated from the same m realizations).
double t_quantile(double alpha, double nu) {
  const double z = test::two_sided_z(alpha);
  return z + (z * z * z + z) / (4 * nu) +
         (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * nu * nu);
}

struct ReducedStudy : ::testing::Test {
  static void SetUpTestSuite() {
    RigConfig rig = load_rig_config(default_config_path());
    rig.samples = 6000;
    settings_.realization_begin = 0;
    settings_.realization_end = kM;
    settings_.iterations = 3;
    const auto rows = run_study(rig, settings_);
    summary_ = new StudySummary(summarize(rig, settings_, rows));
  }
  static void TearDownTestSuite() { delete summary_; }

  static const MethodStats& method(Method m) {
    for (const auto& s : summary_->methods)
      if (s.method == m) return s;
    throw std::runtime_error("method missing");
  }
  // Every iteration with an update, the first included: the theory and the data-based
  // intervals account for the first update's coloured residual (estimator.hpp, theory.hpp).
  static std::vector<const IterationStats*> converged(Method m) {
    std::vector<const IterationStats*> out;
    for (const auto& it : method(m).iterations)
      if (it.updates >= 1) out.push_back(&it);
    return out;
  }

  static constexpr std::size_t kM = 40;
  static const double rel_se_std;  // relative sampling error of a std
  static StudySettings settings_;
  static StudySummary* summary_;
};
const double ReducedStudy::rel_se_std = 1.0 / std::sqrt(2.0 * (kM - 1));
StudySettings ReducedStudy::settings_;
StudySummary* ReducedStudy::summary_ = nullptr;

constexpr Eigen::Index kA = 0, kS = 1;  // theta_a, theta_s

TEST_F(ReducedStudy, Method1AndProposedAreUnbiased) {
  const int checks = 2 * 2 * 3;  // methods x parameters x iterations with an update
  const double limit = t_quantile(kFamilyAlpha / checks, kM - 1);
  for (Method m : {Method::kMethod1, Method::kProposed})
    for (const IterationStats* it : converged(m))
      for (Eigen::Index i : {kA, kS})
        EXPECT_LT(std::abs(it->bias_z[i]), limit)
            << method_name(m) << " iteration " << it->iteration << " parameter " << i;
}

TEST_F(ReducedStudy, MonteCarloSpreadMatchesTableI) {
  const int checks = 3 * 2 * 3;
  const double limit = test::two_sided_z(kFamilyAlpha / checks) * rel_se_std;
  for (Method m : {Method::kMethod1, Method::kProposed, Method::kOptimal})
    for (const IterationStats* it : converged(m))
      for (Eigen::Index i : {kA, kS}) {
        ASSERT_TRUE(it->theory_std.has_value());
        EXPECT_LT(std::abs(std::log(it->std[i] / (*it->theory_std)[i])), limit)
            << method_name(m) << " iteration " << it->iteration << " parameter " << i << ": MC "
            << it->std[i] << " theory " << (*it->theory_std)[i];
      }
}

// Ratios of two Monte Carlo stds: bounded as if independent (the methods share the noise, so
// the true sampling error of the ratio is smaller; this bound is conservative).
double ratio_limit(int checks) {
  return test::two_sided_z(kFamilyAlpha / checks) * std::sqrt(2.0) / std::sqrt(2.0 * (40 - 1));
}

TEST_F(ReducedStudy, ThetaASpreadIsComparableAndThetaSSpreadClearlySmallerForProposed) {
  const double limit = ratio_limit(2 * 3);
  const auto m1 = converged(Method::kMethod1);
  const auto prop = converged(Method::kProposed);
  ASSERT_EQ(m1.size(), prop.size());
  for (std::size_t k = 0; k < m1.size(); ++k) {
    // theta_a: the ratio is the one Table I predicts, and that is near one (within 2x).
    const double mc_a = prop[k]->std[kA] / m1[k]->std[kA];
    const double th_a = (*prop[k]->theory_std)[kA] / (*m1[k]->theory_std)[kA];
    EXPECT_LT(std::abs(std::log(mc_a / th_a)), limit) << "MC " << mc_a << " theory " << th_a;
    EXPECT_GT(th_a, 0.5);
    EXPECT_LT(th_a, 2.0);
    // theta_s: significantly below one.
    const double mc_s = prop[k]->std[kS] / m1[k]->std[kS];
    EXPECT_LT(std::log(mc_s) + limit, 0.0) << "std_s(prop)/std_s(m1) = " << mc_s;
  }
}

TEST_F(ReducedStudy, ProposedIsWithinSamplingErrorOfOptimal) {
  const auto prop = converged(Method::kProposed);
  const auto opt = converged(Method::kOptimal);
  const int checks = 2 * 2 * 3;
  const double z = test::two_sided_z(kFamilyAlpha / checks);
  for (std::size_t k = 0; k < prop.size(); ++k)
    for (Eigen::Index i : {kA, kS}) {
      EXPECT_LT(std::abs(std::log(prop[k]->std[i] / opt[k]->std[i])), ratio_limit(checks));
      const double se_diff =
          std::hypot(prop[k]->std[i], opt[k]->std[i]) / std::sqrt(static_cast<double>(kM));
      EXPECT_LT(std::abs(prop[k]->mean[i] - opt[k]->mean[i]), z * se_diff);
    }
}

TEST_F(ReducedStudy, DataBasedIntervalsCoverAtEveryUpdate) {
  const int checks = 3 * 2 * 3;
  const double limit =
      test::two_sided_z(kFamilyAlpha / checks) * std::sqrt(0.95 * 0.05 / static_cast<double>(kM));
  for (Method m : {Method::kMethod1, Method::kProposed, Method::kOptimal})
    for (const IterationStats* it : converged(m))
      for (Eigen::Index i : {kA, kS})
        EXPECT_LT(std::abs(it->coverage[i] - 0.95), limit + 0.5 / kM)
            << method_name(m) << " iteration " << it->iteration << " parameter " << i;
}

TEST_F(ReducedStudy, StopRuleCountsEveryRealizationOnce) {
  // Each realization stops at most once; the first update from the paper's theta_init moves
  // theta by ~40 % (hundreds of its std), so no Wald test can call it insignificant.
  for (const MethodStats& ms : summary_->methods) {
    std::size_t in_histogram = 0;
    for (const auto& [task, count] : ms.stop.histogram) {
      in_histogram += count;
      EXPECT_GE(task, tasks_per_update(ms.method)) << method_name(ms.method);
    }
    EXPECT_EQ(in_histogram, ms.stop.stopped) << method_name(ms.method);
    EXPECT_EQ(ms.stop.stopped + ms.stop.never_stopped, kM) << method_name(ms.method);
  }
}

TEST_F(ReducedStudy, LeastSquaresIsBiasedInThetaS) {
  // The regressor phi = Psi (Cfb + Cff)^-1 y_m holds eps(t) itself (the direct term of
  // psi_s G), so E phi^T e != 0: least squares settles off theta0. One two-sided check.
  const IterationStats& last = method(Method::kLeastSquares).iterations.back();
  EXPECT_GT(std::abs(last.bias_z[kS]), t_quantile(kFamilyAlpha, kM - 1))
      << "ls theta_s mean " << last.mean[kS] << " bias_z " << last.bias_z[kS];
  RecordProperty("ls_theta_s_relative_bias", std::to_string(last.mean[kS] / 3e-5 - 1.0));
}

// --- slices, merge and threads -------------------------------------------------------------

RigConfig small_rig() {
  RigConfig rig = load_rig_config(default_config_path());
  rig.samples = 2000;
  return rig;
}

StudySettings small_settings(std::uint64_t begin, std::uint64_t end) {
  StudySettings s;
  s.methods = {Method::kMethod1, Method::kMethod2, Method::kProposed};
  s.realization_begin = begin;
  s.realization_end = end;
  s.iterations = 2;
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("ffrig_study_test_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

void run_to(const std::string& dir, const StudySettings& s) {
  const RigConfig rig = small_rig();
  StudyRecord rec;
  rec.settings = s;
  rec.config_text = slurp(default_config_path());
  rec.samples = rig.samples;
  rec.seed = rig.seed;
  finish_study(dir, rec, run_study(rig, s));
}

// theta.csv's numbers are formatted straight into a buffer written in 64 KiB pieces: the text
// is fmt::format("{}") of each number (shortest round trip; NaN as "nan"), across the fixed /
// exponent boundaries, signed zeros and extremes, over enough rows to span several pieces.
TEST(StudyFiles, ThetaCsvHasEachNumbersShortestForm) {
  const std::vector<double> values = {
      1e-5,     1e-4,    0.1,         100000.0, 1e16,
      1e15,     -0.0,    0.0,         5e-324,   1.7976931348623157e308,
      1.0 / 3,  -2.5e-8, 123456789.0, NAN,      INFINITY,
      -INFINITY};
  std::vector<ThetaRow> rows;
  std::string expected =
      "method,realization,iteration,theta_a,theta_s,tasks,updates,"
      "data_std_a,data_std_s,failed,converged_after\n";
  auto num = [](double v) { return std::isnan(v) ? std::string("nan") : fmt::format("{}", v); };
  for (std::size_t i = 0; i < 5000; ++i) {
    ThetaRow r;
    r.method = i % 2 ? Method::kProposed : Method::kMethod1;
    r.realization = i * 7919;
    r.iteration = static_cast<int>(i % 11);
    r.tasks = static_cast<std::int64_t>(i);
    r.updates = static_cast<int>(i / 3);
    r.failed = i % 5 == 0;
    r.converged_after = i % 3 ? -1 : static_cast<std::int64_t>(i % 13);
    r.theta = Eigen::Vector2d(values[i % values.size()], values[(i * 5 + 1) % values.size()] * i);
    r.data_std = Eigen::Vector2d(values[(i + 3) % values.size()], 1.0 / (1.0 + i));
    expected +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", method_name(r.method), r.realization,
                    r.iteration, num(r.theta[0]), num(r.theta[1]), r.tasks, r.updates,
                    num(r.data_std[0]), num(r.data_std[1]), r.failed ? 1 : 0, r.converged_after);
    rows.push_back(r);
  }
  const std::string dir = temp_dir("csv");
  std::filesystem::create_directories(dir);
  write_theta_csv(dir + "/theta.csv", {"a", "s"}, rows);
  const std::string text = slurp(dir + "/theta.csv");
  std::filesystem::remove_all(dir);
  EXPECT_GT(text.size(), std::size_t{3} << 16);
  EXPECT_EQ(text, expected);
}

TEST(StudySlices, TwoMergedSlicesEqualTheWholeRun) {
  const std::string whole = temp_dir("whole"), a = temp_dir("a"), b = temp_dir("b"),
                    merged = temp_dir("merged");
  run_to(whole, small_settings(0, 6));
  run_to(b, small_settings(4, 6));  // out of order on purpose
  run_to(a, small_settings(0, 4));
  const MergedStudy m = merge_slices({b, a});
  finish_study(merged, m.record, m.rows);
  for (const char* f :
       {"theta.csv", "summary.json", "reference.csv", "worst_case.csv", "report.md", "config.toml"})
    EXPECT_EQ(slurp(whole + "/" + f), slurp(merged + "/" + f)) << f;
  EXPECT_THROW(merge_slices({a, a}), Error);  // overlapping slices
  for (const auto& d : {whole, a, b, merged}) std::filesystem::remove_all(d);
}

TEST(StudySlices, SlicesOfDifferentLoopSourcesDoNotMerge) {
  // Superposed and simulated tasks agree only to rounding: one study must not mix them.
  const std::string a = temp_dir("loop_a"), b = temp_dir("loop_b");
  StudySettings first = small_settings(0, 2), second = small_settings(2, 4);
  second.loop = LoopSource::kSimulated;
  run_to(a, first);
  run_to(b, second);
  try {
    merge_slices({a, b});
    ADD_FAILURE() << "merge accepted slices of different loop sources";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("loop"), std::string::npos) << e.what();
  }
  for (const auto& d : {a, b}) std::filesystem::remove_all(d);
}

TEST(StudySlices, ARealizationGetsTheSameNumbersInAnySlice) {
  const RigConfig rig = small_rig();
  const auto alone = run_realization(rig, small_settings(5, 6), 5);
  auto rows = run_study(rig, small_settings(3, 7));
  std::vector<ThetaRow> five;
  for (const auto& r : rows)
    if (r.realization == 5) five.push_back(r);
  ASSERT_EQ(five.size(), alone.size());
  sort_rows(five, small_settings(0, 1).methods);
  for (std::size_t i = 0; i < five.size(); ++i) EXPECT_EQ(five[i].theta, alone[i].theta);
}

TEST(StudyThreads, ResultsDoNotDependOnTheThreadCount) {
  const RigConfig rig = small_rig();
  StudySettings s = small_settings(0, 5);
  s.threads = 1;
  const auto one = run_study(rig, s);
  s.threads = 3;
  const auto three = run_study(rig, s);
  ASSERT_EQ(one.size(), three.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].method, three[i].method);
    EXPECT_EQ(one[i].realization, three[i].realization);
    EXPECT_EQ(one[i].iteration, three[i].iteration);
    EXPECT_EQ(one[i].theta, three[i].theta);  // bit for bit
    EXPECT_TRUE(one[i].data_std.cwiseEqual(three[i].data_std).count() == one[i].data_std.size() ||
                one[i].iteration == 0);
  }
}

TEST(StudyLockstep, ResultsDoNotDependOnTheLockstepBatches) {
  const RigConfig rig = small_rig();
  StudySettings s = small_settings(0, 5);
  s.threads = 1;
  s.lockstep = 1;
  const auto one = run_study(rig, s);
  s.lockstep = 3;  // batches of 3 and 2
  const auto three = run_study(rig, s);
  ASSERT_EQ(one.size(), three.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].theta, three[i].theta);  // bit for bit
    EXPECT_EQ(one[i].failed, three[i].failed);
  }
}

TEST(StudyLoop, SuperposedAndSimulatedTasksGiveTheSameStudy) {
  // The two loop sources differ by the simulated loop's rounding (~1.5e-13 m, 6e-6 of the
  // noise; superposed_loop_test). Even if all of it lined up with the regressor over the N
  // samples, it would move theta by sqrt(N) 6e-6 ~ 3e-4 of the update's std: 1e-2 std bounds it.
  const RigConfig rig = small_rig();
  StudySettings s = small_settings(0, 4);
  s.methods = {Method::kLeastSquares, Method::kMethod1, Method::kMethod2, Method::kProposed,
               Method::kOptimal};
  s.loop = LoopSource::kSimulated;
  const auto simulated = run_study(rig, s);
  s.loop = LoopSource::kSuperposed;
  const auto superposed = run_study(rig, s);
  ASSERT_EQ(simulated.size(), superposed.size());
  for (std::size_t i = 0; i < simulated.size(); ++i) {
    const ThetaRow& a = simulated[i];
    const ThetaRow& b = superposed[i];
    ASSERT_EQ(a.method, b.method);
    ASSERT_EQ(a.iteration, b.iteration);
    EXPECT_EQ(a.failed, b.failed);
    if (a.iteration == 0) {
      EXPECT_EQ(a.theta, b.theta);
      continue;
    }
    for (Eigen::Index p = 0; p < a.theta.size(); ++p)
      EXPECT_LT(std::abs(a.theta[p] - b.theta[p]), 1e-2 * a.data_std[p])
          << method_name(a.method) << " realization " << a.realization << " iteration "
          << a.iteration << " parameter " << p;
  }
}

}  // namespace
}  // namespace ffrig::study
