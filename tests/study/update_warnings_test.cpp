// The study's per-update warnings (issue 17): counted per method and kind with the worst
// number, by hand; raised by the study's own updates on a plant outside the model set (a
// resonance) and not on the exact plant; and summary.json carries them and the feedback checks.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ffrig/config_file.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/study/outputs.hpp"
#include "ffrig/study/update_warnings.hpp"

namespace ffrig::study {
namespace {

UpdateWarnings not_white(std::int64_t task, double p) {
  UpdateWarnings u;
  u.method = Method::kProposed;
  u.task = task;
  u.diagnostics.computed = true;
  u.diagnostics.whiteness_p = p;
  u.warnings = {
      "prop: model set: residual not white: Ljung-Box Q = 50 at lags 1..20 (20 dof "
      "after the AR(0) noise model), p = " +
      std::to_string(p) + " < 0.01: the plant is outside the model set"};
  return u;
}

TEST(StudyWarnings, CountedPerKindWithTheWorstNumber) {
  UpdateWarnings quiet;
  quiet.method = Method::kProposed;
  quiet.task = 2;
  UpdateWarnings other;
  other.method = Method::kMethod1;
  other.warnings = {"m1: update failed: singular"};
  const auto w = count_warnings({not_white(0, 1e-3), not_white(1, 1e-5), quiet, other},
                                {Method::kMethod1, Method::kProposed});
  ASSERT_EQ(w.size(), 2u);
  const MethodWarnings& prop = w[1];
  EXPECT_EQ(prop.updates, 3);
  EXPECT_EQ(prop.updates_with_warnings, 2);
  ASSERT_EQ(prop.kinds.size(), 1u);
  EXPECT_EQ(prop.kinds[0].kind, "model set: residual not white: Ljung-Box Q");
  EXPECT_EQ(prop.kinds[0].updates, 2);
  EXPECT_EQ(prop.kinds[0].worst_value, 1e-5);  // the least p is the worst
  EXPECT_EQ(prop.kinds[0].worst_task, 1);
  ASSERT_EQ(w[0].kinds.size(), 1u);
  EXPECT_EQ(w[0].kinds[0].kind, "update failed: singular");
  EXPECT_TRUE(std::isnan(w[0].kinds[0].worst_value));  // no number ranks it
  const std::vector<std::string> lines = describe(w);
  bool counted = false;
  for (const auto& l : lines) counted = counted || l.find("in 2 of 3 (worst p = 1e-05") != l.npos;
  EXPECT_TRUE(counted) << lines.size();
}

StudySettings two_methods() {
  StudySettings s;
  s.methods = {Method::kMethod1, Method::kProposed};
  s.realization_begin = 0;
  s.realization_end = 2;
  s.iterations = 2;
  return s;
}

RigConfig paper(std::size_t samples = 2000) {
  RigConfig rig = load_rig_config(default_config_path());
  rig.samples = samples;
  return rig;
}

// The exact plant times a 300 Hz resonance (zeta 0.02, DC gain 1): outside the model set.
RigConfig resonant() {
  RigConfig c = paper(6000);
  const double w = 2 * M_PI * 300.0, zeta = 0.02, rad = std::exp(-zeta * w * c.Ts);
  const double wd = w * std::sqrt(1 - zeta * zeta) * c.Ts;
  const Polynomial a({1.0, -2 * rad * std::cos(wd), rad * rad});
  c.plant_form = PlantForm::kCustom;
  c.custom_plant =
      exact_plant(c.basis, c.theta0)
          .series(TransferFunction(Polynomial({1.0 - 2 * rad * std::cos(wd) + rad * rad}), a));
  return c;
}

TEST(StudyWarnings, TheExactPlantRaisesNoneAndAResonanceRaisesModelSetWarnings) {
  const StudySettings s = two_methods();
  // The exact plant: each of the 3 tests of the 4 updates false-alarms with probability 0.01,
  // so 2 or more alarms have probability ~C(12, 2) 1e-4 < 1%.
  int false_alarms = 0;
  for (const MethodWarnings& mw :
       count_warnings(diagnose_realizations(paper(), s, 0, 1), s.methods)) {
    EXPECT_EQ(mw.updates, 2) << method_name(mw.method);
    for (const WarningKind& k : mw.kinds) false_alarms += k.updates;
  }
  EXPECT_LE(false_alarms, 1);
  for (const MethodWarnings& mw :
       count_warnings(diagnose_realizations(resonant(), s, 0, 1), s.methods)) {
    EXPECT_EQ(mw.updates, 2) << method_name(mw.method);
    int model_set = 0;
    for (const WarningKind& k : mw.kinds)
      if (k.kind.rfind("model set:", 0) == 0) model_set += k.updates;
    EXPECT_GE(model_set, 1) << method_name(mw.method);
  }
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The record of paper()'s study of two_methods().
StudyRecord paper_record() {
  const RigConfig rig = paper();
  StudyRecord rec;
  rec.settings = two_methods();
  rec.config_text = slurp(default_config_path());
  rec.samples = rig.samples;
  rec.seed = rig.seed;
  return rec;
}

TEST(StudyWarnings, SummaryJsonHasTheWarningsAndTheFeedbackChecks) {
  const auto dir = (std::filesystem::temp_directory_path() /
                    ("ffrig_study_warnings_" + std::to_string(::getpid())))
                       .string();
  const RigConfig rig = paper();
  const StudyRecord rec = paper_record();
  finish_study(dir, rec, run_study(rig, rec.settings));
  const auto j = nlohmann::json::parse(slurp(dir + "/summary.json"));
  std::filesystem::remove_all(dir);
  for (const char* m : {"m1", "prop"}) {
    ASSERT_TRUE(j["model_set_warnings"].contains(m)) << m;
    EXPECT_EQ(j["model_set_warnings"][m]["updates"], 2) << m;
    EXPECT_EQ(j["model_set_warnings"][m]["realizations"], nlohmann::json::array({0})) << m;
    EXPECT_TRUE(j["model_set_warnings"][m]["warnings"].is_array()) << m;
  }
  const auto& fb = j["feedback"];
  // The paper's loop (docs/paper-setup.md): stable, max|S| ~ 1.98 at ~22 Hz, margins finite.
  EXPECT_TRUE(fb["closed_loop_stable"].get<bool>());
  EXPECT_NEAR(fb["max_sensitivity"].get<double>(), 1.98, 0.01);
  EXPECT_NEAR(fb["modulus_margin"].get<double>() * fb["max_sensitivity"].get<double>(), 1.0, 1e-12);
  for (const char* k : {"max_complementary", "gain_margin", "phase_margin_deg"})
    EXPECT_TRUE(fb[k].is_number()) << k;
  EXPECT_TRUE(fb["warnings"].is_array());
}

// ffrig-study starts the diagnosed realizations beside its Monte Carlo (start_diagnosis) and
// hands them to finish_study: every file is the one finish_study writes when it runs them
// itself, byte for byte.
TEST(StudyWarnings, DiagnosisStartedEarlyWritesTheSameFiles) {
  const auto base =
      std::filesystem::temp_directory_path() / ("ffrig_study_early_" + std::to_string(::getpid()));
  const RigConfig rig = paper();
  const StudyRecord rec = paper_record();
  std::future<std::vector<UpdateWarnings>> early = start_diagnosis(rec);
  const std::vector<ThetaRow> rows = run_study(rig, rec.settings);
  finish_study((base / "early").string(), rec, rows, &early);
  finish_study((base / "late").string(), rec, rows);
  int files = 0;
  for (const auto& f : std::filesystem::directory_iterator(base / "late")) {
    const std::string name = f.path().filename().string();
    EXPECT_EQ(slurp((base / "early" / name).string()), slurp(f.path().string())) << name;
    ++files;
  }
  std::filesystem::remove_all(base);
  EXPECT_GE(files, 5);
}

}  // namespace
}  // namespace ffrig::study
