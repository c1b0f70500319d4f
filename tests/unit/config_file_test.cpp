#include "ffrig/config_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "error_message.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/csv.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/toml_origins.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig {
namespace {

std::string error_of(const std::string& toml) {
  return test::error_message<ConfigError>([&] { parse_rig_config(toml, "test.toml"); });
}

TEST(ConfigFile, ShippedFileIsThePapersSetup) {
  const RigConfig f = load_rig_config(default_config_path());
  const RigConfig p = paper_setup();
  EXPECT_EQ(f.Ts, p.Ts);
  EXPECT_EQ(f.samples, p.samples);
  EXPECT_EQ(f.tasks, p.tasks);
  EXPECT_EQ(f.seed, p.seed);
  ASSERT_EQ(f.basis.size(), p.basis.size());
  for (std::size_t i = 0; i < p.basis.size(); ++i) {
    EXPECT_EQ(f.basis[i].name, p.basis[i].name);
    EXPECT_EQ(f.basis[i].psi, p.basis[i].psi);
  }
  EXPECT_EQ(f.theta0, p.theta0);
  EXPECT_EQ(f.theta_init, p.theta_init);
  EXPECT_EQ(f.plant_form, PlantForm::kExact);
  EXPECT_EQ(f.feedback.num(), p.feedback.num());
  EXPECT_EQ(f.feedback.den(), p.feedback.den());
  EXPECT_EQ(f.noise.model, p.noise.model);
  EXPECT_EQ(f.noise.lambda, p.noise.lambda);
  EXPECT_EQ(f.reference.moves, p.reference.moves);
  EXPECT_EQ(f.reference.j_max, p.reference.j_max);
  EXPECT_EQ(f.estimator.method, p.estimator.method);
  EXPECT_EQ(f.estimator.bootstrap_max_steps, p.estimator.bootstrap_max_steps);
  EXPECT_EQ(f.limits.lower, p.limits.lower);
  EXPECT_EQ(f.limits.upper, p.limits.upper);
}

TEST(ConfigFile, EmptyFileIsThePapersSetup) {
  const RigConfig c = parse_rig_config("", "empty.toml");
  EXPECT_EQ(c.theta0, paper_setup().theta0);
}

TEST(ConfigFile, UnknownKeysAndSectionsAreErrorsWithTheirLine) {
  EXPECT_NE(error_of("[rig]\nTss = 1e-3\n").find("test.toml:2:"), std::string::npos);
  EXPECT_NE(error_of("[rig]\nTss = 1e-3\n").find("unknown key 'Tss'"), std::string::npos);
  EXPECT_NE(error_of("[rigg]\n").find("unknown section [rigg]"), std::string::npos);
  // Process sections belong to the processes.
  EXPECT_EQ(error_of("[controller]\nclock = \"lockstep\"\n"), "");
}

TEST(ConfigFile, BadValuesAreNamed) {
  const std::string m = error_of("[tuning]\nmethod = \"iv\"\n");
  EXPECT_NE(m.find("[tuning] method"), std::string::npos) << m;
  EXPECT_NE(m.find("valid: ls, m1, m2, prop, opt"), std::string::npos) << m;
  EXPECT_NE(error_of("[rig]\nsamples = \"many\"\n").find("expected an integer"), std::string::npos);
  EXPECT_NE(error_of("[tuning]\ntheta_init = [1.0]\n").find("theta_init"), std::string::npos);
  EXPECT_NE(error_of("[noise]\nmodel = \"pink\"\n").find("unknown noise model"), std::string::npos);
  EXPECT_NE(error_of("[noise]\nmodel = \"coloured\"\n").find("h_num"), std::string::npos);
  EXPECT_NE(error_of("[feedback]\nnum = [1.0, 2.0]\n").find("strictly proper"), std::string::npos);
  EXPECT_NE(error_of("[rig] = 3").find("test.toml:1:"), std::string::npos);  // TOML syntax
}

// Issue 17: a check across sections (run after every key was read) names the line of the key
// to blame: the user's own file and line, as a key read wrong does.
TEST(ConfigFile, CrossSectionMistakesNameTheLineOfTheKeyToBlame) {
  EXPECT_EQ(error_of("[rig]\nTs = 1e-3\n[feedback]\nnum = [1.0, 2.0]\nden = [1.0]\n"),
            "test.toml:4:7: [feedback] Cfb must be strictly proper (num[0] = 0)");
  // Positive feedback around the paper's double integrator: unstable.
  const std::string unstable = error_of(
      "\n[feedback]\nnum = [0.0, -7.444e4, 1.47e5, -7.259e4]\n"
      "den = [1.0, -2.736, 2.49, -0.7537]\n");
  EXPECT_EQ(unstable.rfind("test.toml:3:7: [feedback] the closed loop P/(1+P Cfb) is unstable", 0),
            0u)
      << unstable;
  const std::string long_ref = error_of(
      "[reference]\ndwell = 0.3\nmoves = [0.1, -0.1, 0.1]\n"
      "[rig]\nsamples = 2000\n");
  EXPECT_EQ(long_ref.rfind("test.toml:3:9: [reference] the reference ends at t = ", 0), 0u)
      << long_ref;
  EXPECT_EQ(error_of("# a comment\n[tuning]\ntheta_init = [1.0, 2.0, 3.0]\n"),
            "test.toml:3:14: [tuning] theta_init has 3 entries, the basis 2");
  EXPECT_EQ(error_of("[reference]\nv_max = -0.5\n"),
            "test.toml:2:9: [reference] v_max = -0.5 must be finite and > 0");
  // A three-function basis with the paper's theta0 left as it is: the basis's line is named.
  EXPECT_EQ(error_of("[basis]\nfunctions = [{name = \"v\", difference = 1}, {name = \"a\", "
                     "difference = 2},\n  {name = \"j\", difference = 3}]\n"
                     "[tuning]\ntheta_init = [1.0, 2.0, 3.0]\n"),
            "test.toml:2:13: [plant] theta0 has 2 entries, the basis 3");
  // The key to blame (moves) kept its default: its section's header is named.
  const std::string dwell = error_of("[reference]\ndwell = 5.0\n");
  EXPECT_EQ(dwell.rfind("test.toml:1:1: [reference] the reference ends at t = ", 0), 0u) << dwell;
}

// The session's rig.toml is written anew; each of its values is traced back to the user's
// file:line:col, or to the --set that gave it (ffrig-config --origins).
TEST(ConfigFile, OriginsTraceTheWrittenFileBackToTheUsersLines) {
  toml::table root =
      parse_toml_text("# mine\n[rig]\n\nTs = 1e-3\n[tuning]\nmethod = \"m1\"\n", "stage.toml");
  apply_overrides(root, {"rig.tasks=3"});
  const std::string text = to_toml_text(root);
  std::map<std::string, std::string> from_line;  // the written line's text -> its origin
  std::istringstream lines(text);
  std::vector<std::string> written;
  for (std::string l; std::getline(lines, l);) written.push_back(l);
  for (const TomlOrigin& o : toml_origins(root, "stage.toml", text))
    from_line[written.at(static_cast<std::size_t>(o.line - 1))] = o.from;
  EXPECT_EQ(from_line["Ts = 0.001"], "stage.toml:4:6");
  EXPECT_EQ(from_line["method = 'm1'"], "stage.toml:6:10");
  EXPECT_EQ(from_line["tasks = 3"], "--set rig.tasks=3");
  EXPECT_EQ(from_line["[tuning]"], "stage.toml:5:1");
}

// Every config value that could send a non-finite or out-of-bounds force is refused at start,
// naming the file and the key (issue 12).
TEST(ConfigFile, ValuesThatWouldSendABadForceAreRefused) {
  EXPECT_NE(error_of("[tuning]\ntheta_init = [nan, 1e-5]\n")
                .find("test.toml:2:14: [tuning] theta_init: theta_a = nan is not finite"),
            std::string::npos);
  EXPECT_NE(error_of("[tuning]\ntheta_init = [16.0, inf]\n")
                .find("test.toml:2:14: [tuning] theta_init: theta_s = inf is not finite"),
            std::string::npos);
  EXPECT_NE(error_of("[tuning]\ntheta_init = [2000.0, 1e-5]\n")
                .find("test.toml:2:14: [tuning] theta_init: theta_a = 2000 is not below its upper "
                      "bound 1000"),
            std::string::npos);
  EXPECT_NE(error_of("[tuning]\ntheta_init = [-0.0, 1e-5]\n")
                .find("theta_a = -0 is not above its lower bound 0"),
            std::string::npos);
  EXPECT_NE(error_of("[limits]\nlower = [100.0, 0.0]\nupper = [10.0, 1.0]\n")
                .find("test.toml:2:9: [limits] lower[0] = 100 is not below upper[0] = 10"),
            std::string::npos);
  EXPECT_NE(error_of("[limits]\nmax_relative_step = inf\n")
                .find("test.toml:2:21: [limits] max_relative_step = inf must be finite"),
            std::string::npos);
  // NaN is refused where the number is read, with its line.
  EXPECT_NE(error_of("[limits]\nmax_relative_step = nan\n").find("max_relative_step: must be in"),
            std::string::npos);
  EXPECT_NE(error_of("[limits]\nmin_step = [1.0, nan]\n")
                .find("test.toml:2:12: [limits] min_step[1] = nan must be finite"),
            std::string::npos);
  EXPECT_NE(error_of("[limits]\nsign = [\"positive\", \"up\"]\n").find("sign: 'up' is not one of"),
            std::string::npos);
  EXPECT_NE(error_of("[limits]\nsign = [\"positive\", \"negative\"]\n")
                .find("[tuning] theta_init: theta_s = 1e-05 is not negative"),
            std::string::npos);
}

TEST(ConfigFile, LimitsKeysAreRead) {
  const RigConfig c = parse_rig_config(
      "[limits]\nsign = [\"positive\", \"any\"]\nmin_step = [2.0, 3e-6]\n", "test.toml");
  ASSERT_EQ(c.limits.sign.size(), 2u);
  EXPECT_EQ(c.limits.sign[0], SignConstraint::kPositive);
  EXPECT_EQ(c.limits.sign[1], SignConstraint::kAny);
  EXPECT_EQ(c.limits.min_step, Eigen::Vector2d(2.0, 3e-6));
  EXPECT_EQ(load_rig_config(default_config_path()).limits.min_step, paper_setup().limits.min_step);
}

TEST(ConfigFile, MissingFileIsNamed) {
  try {
    load_rig_config("/nonexistent/rig.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.toml"), std::string::npos);
  }
}

TEST(ConfigFile, CustomPlantAndBasis) {
  const RigConfig c = parse_rig_config(R"(
[basis]
functions = [ { name = "a", difference = 2 }, { name = "f", coefficients = [1.0] } ]
[plant]
form = "custom"
theta0 = [22.0, 0.0]
num = [1.7e-9]
den = [1.0, -1.9, 0.9]
[tuning]
theta_init = [16.0, 0.0]
)",
                                       "custom.toml");
  EXPECT_EQ(c.basis.names(), (std::vector<std::string>{"a", "f"}));
  EXPECT_EQ(c.plant_form, PlantForm::kCustom);
  EXPECT_EQ(true_plant(c).den().coefficients(), (std::vector<double>{1.0, -1.9, 0.9}));
  EXPECT_EQ(c.limits.lower.size(), 0);  // the paper's bounds do not carry over
}

TEST(Csv, ReferenceExport) {
  const RigConfig c = paper_setup();
  const ReferenceSignals s = sample_reference(ThirdOrderSetpoint(c.reference), c.Ts, 2000);
  const std::string path = testing::TempDir() + "/ffrig_reference.csv";
  write_reference_csv(path, s);
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "t,r,v,a,j,s");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 2000);
  EXPECT_THROW(write_reference_csv("/nonexistent/dir/r.csv", s), Error);
}

}  // namespace
}  // namespace ffrig
