// The multi-axis study's engine and files (mimo_study.hpp, mimo_outputs.hpp) on the coupled
// H-drive of tests/unit/mimo_setup.hpp: rows that do not depend on the thread count, each row the
// update estimate_mimo_update gives on that realization's tasks, the noise-free study recovering
// theta0 in one update, and the files naming every entry (Table I's analogue "n/a" with its
// reason for ls and m2).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_estimator.hpp"
#include "ffrig/study/mimo_figures.hpp"
#include "ffrig/study/mimo_outputs.hpp"
#include "ffrig/study/mimo_study.hpp"
#include "mimo_study_setup.hpp"

namespace ffrig::study {
namespace {

StudySettings small(int realizations, int iterations) {
  StudySettings st;
  st.methods = {Method::kLeastSquares, Method::kMethod1, Method::kMethod2, Method::kProposed,
                Method::kOptimal};
  st.realization_end = static_cast<std::uint64_t>(realizations);
  st.iterations = iterations;
  return st;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool same_rows(const std::vector<ThetaRow>& a, const std::vector<ThetaRow>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const ThetaRow &x = a[i], &y = b[i];
    if (x.method != y.method || x.realization != y.realization || x.iteration != y.iteration ||
        x.tasks != y.tasks || x.updates != y.updates || x.failed != y.failed || x.theta != y.theta)
      return false;
    for (Eigen::Index p = 0; p < x.data_std.size(); ++p)
      if (!(x.data_std[p] == y.data_std[p] ||
            (std::isnan(x.data_std[p]) && std::isnan(y.data_std[p]))))
        return false;
  }
  return true;
}

TEST(MimoStudy, RowsDoNotDependOnTheThreadCount) {
  const MimoStudySetup s = study_setup(test::hdrive(), 1500);
  StudySettings st = small(3, 2);
  st.threads = 1;
  const auto one = run_mimo_study(s, st);
  st.threads = 2;
  const auto two = run_mimo_study(s, st);
  ASSERT_EQ(one.size(), 5u * 3u * 3u);
  EXPECT_TRUE(same_rows(one, two));
  // A slice gives the same rows as the whole study (realization l's noise is its own).
  st.realization_begin = 2;
  st.realization_end = 3;
  const auto slice = run_mimo_study(s, st);
  std::vector<ThetaRow> of_two;
  for (const ThetaRow& r : one)
    if (r.realization == 2) of_two.push_back(r);
  EXPECT_TRUE(same_rows(slice, of_two));
}

TEST(MimoStudy, EachRowIsTheUpdateOfThatRealizationsTasks) {
  const test::HDrive h = test::hdrive();
  const MimoStudySetup s = study_setup(h, 1500);
  StudySettings st = small(2, 2);
  st.methods = {Method::kMethod2, Method::kProposed};
  const auto rows = run_mimo_study(s, st);
  // m2 of realization 1: tasks 0 and 1 with theta_init, tasks 2 and 3 with theta^1.
  MimoLoop loop(*s.model.true_plant, s.model, s.noise, s.reference, s.seed);
  Eigen::VectorXd theta = s.theta_init;
  EstimatorConfig est;
  est.method = Method::kMethod2;
  for (int k = 1; k <= 2; ++k) {
    MimoTaskData a, b;
    loop.run_task(theta, 2 * (k - 1), 1, a);
    loop.run_task(theta, 2 * (k - 1) + 1, 1, b);
    const Update u = estimate_mimo_update(s.model, est, a, &b).update;
    theta = u.theta_next;
    const ThetaRow& row = rows[static_cast<std::size_t>(3 + k)];  // realization 1 of m2
    ASSERT_EQ(row.realization, 1u);
    ASSERT_EQ(row.iteration, k);
    EXPECT_EQ(row.tasks, 2 * k);
    EXPECT_TRUE(row.theta == theta) << "update " << k;
    EXPECT_TRUE(row.data_std == u.std);
  }
}

TEST(MimoStudy, NoiseFreeStudyRecoversThetaZeroInOneUpdate) {
  MimoStudySetup s = study_setup(test::hdrive(), 3000);
  s.noise.model = NoiseModel::kNone;
  StudySettings st = small(1, 1);
  for (const ThetaRow& r : run_mimo_study(s, st)) {
    if (r.iteration == 0) continue;
    for (Eigen::Index i = 0; i < s.theta0.size(); ++i)
      EXPECT_NEAR(r.theta[i], s.theta0[i], 1e-7 * std::abs(s.theta0[i]))
          << method_name(r.method) << " " << s.names()[static_cast<std::size_t>(i)];
  }
}

TEST(MimoStudy, FilesNameEveryEntryAndSayWhereTableIDoesNotApply) {
  const MimoStudySetup s = study_setup(test::hdrive(), 1500);
  StudySettings st = small(4, 2);
  const auto rows = run_mimo_study(s, st);
  const MimoStudySummary summary = summarize_mimo(s, st, rows);
  StudyRecord rec;
  rec.settings = st;
  rec.samples = s.samples();
  rec.seed = s.seed;
  const std::string dir = testing::TempDir() + "mimo_study_" + std::to_string(getpid());
  write_mimo_outputs(dir, rec, s, rows, summary);
  const std::string csv = slurp(dir + "/theta.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "method,realization,iteration,\"theta_v[x,x]\",\"theta_a[x,x]\",\"theta_a[x,y]\","
            "\"theta_a[y,x]\",\"theta_v[y,y]\",\"theta_a[y,y]\",tasks,updates,\"data_std_v[x,x]\","
            "\"data_std_a[x,x]\",\"data_std_a[x,y]\",\"data_std_a[y,x]\",\"data_std_v[y,y]\","
            "\"data_std_a[y,y]\",failed,converged_after");
  const auto j = nlohmann::json::parse(slurp(dir + "/summary.json"));
  EXPECT_EQ(j["study"]["axes"], nlohmann::json({"x", "y"}));
  const auto& ls = j["methods"]["ls"]["iterations"][1]["entries"]["a[x,y]"];
  EXPECT_TRUE(ls["theory_std"].is_string());
  EXPECT_NE(ls["theory_std"].get<std::string>().find("biased"), std::string::npos);
  const auto& m2 = j["methods"]["m2"]["iterations"][2]["entries"]["v[y,y]"];
  EXPECT_NE(m2["theory_std"].get<std::string>().find("second-task"), std::string::npos);
  for (const char* m : {"m1", "prop", "opt"}) {
    const auto& e = j["methods"][m]["iterations"][1]["entries"]["a[y,x]"];
    EXPECT_TRUE(e["theory_std"].is_number()) << m;
    EXPECT_TRUE(e["coverage"].is_number()) << m;
    EXPECT_TRUE(e["bias"].is_number()) << m;
  }
  const std::string report = slurp(dir + "/report.md");
  EXPECT_NE(report.find("| prop | 2 |"), std::string::npos);
  EXPECT_NE(report.find("a[x,y]"), std::string::npos);
  EXPECT_EQ(summary.worst_cases.size(), 5u);
  EXPECT_EQ(summary.worst_cases[0].e_wc.size(), 2u);
  const auto failed = draw_mimo_figures(dir, s, st, rows, summary);
  EXPECT_TRUE(failed.empty()) << failed.front();
  for (const char* f :
       {"fig4_theta.png", "fig5_worst_case_error_x.png", "fig5_worst_case_error_y.png",
        "fig6_cumulative_spectrum_x.png", "fig6_cumulative_spectrum_y.png"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/" + f)) << f;
  std::filesystem::remove_all(dir);
}

TEST(MimoStudy, RefusesASetupThatDoesNotFit) {
  MimoStudySetup s = study_setup(test::hdrive(), 500);
  s.theta_init.resize(4);
  EXPECT_THROW(run_mimo_study(s, small(1, 1)), ConfigError);
  s = study_setup(test::hdrive(), 500);
  s.noise.lambda = {1e-8};
  EXPECT_THROW(run_mimo_study(s, small(1, 1)), ConfigError);
}

}  // namespace
}  // namespace ffrig::study
