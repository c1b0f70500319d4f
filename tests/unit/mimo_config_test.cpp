// The multi-axis config (mimo_config.hpp): the example files load into the core structures,
// refusals name the file, line, table and key with the reason, a one-axis [[axes]] file is the
// one-axis config it stands for, and a file without [[axes]] is read as before.
#include "ffrig/mimo_config.hpp"

#include <gtest/gtest.h>

#include "error_message.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/config_keys.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

const std::string kGantry = std::string(FFRIG_SOURCE_DIR) + "/examples/gantry/gantry.toml";
const std::string kGantry3 = std::string(FFRIG_SOURCE_DIR) + "/tests/gantry/gantry3.toml";
const std::string kOneAxis = std::string(FFRIG_SOURCE_DIR) + "/tests/gantry/one_axis.toml";

std::string error_of(const std::string& toml) {
  return test::error_message<ConfigError>([&] { parse_rig_config(toml, "test.toml"); });
}

// A [[feedforward]] entry of drive <- reference with `rest` (its functions, theta0, ...).
std::string entry(const std::string& drive, const std::string& reference,
                  const std::string& rest =
                      "functions = [{ name = \"a\", difference = 2 }]\n"
                      "theta0 = [1.0]\ntheta_init = [1.0]\n") {
  return "\n[[feedforward]]\ndrive = \"" + drive + "\"\nreference = \"" + reference + "\"\n" + rest;
}

// Two axes x, y and the entries given (a valid file when `entries` are).
std::string two_axes(const std::string& entries, const std::string& extra = "") {
  return extra + R"(
[[axes]]
name = "x"
[[axes]]
name = "y"
)" + entries;
}

// The diagonal a[x,x] = 22 kg, a[y,y] = 14 kg.
std::string diagonal_entry(const std::string& axis, double theta0, double theta_init) {
  return entry(axis, axis,
               "functions = [{ name = \"a\", difference = 2 }]\n" +
                   ("theta0 = [" + std::to_string(theta0) + "]\n") +
                   ("theta_init = [" + std::to_string(theta_init) + "]\n"));
}
const std::string kDiagonal = diagonal_entry("x", 22.0, 16.0) + diagonal_entry("y", 14.0, 10.0);

TEST(MimoConfig, TheGantryLoadsIntoTheCoreStructures) {
  const RigConfig c = load_rig_config(kGantry);
  ASSERT_TRUE(c.mimo);
  const MimoConfig& m = *c.mimo;
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.axis_names(), (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(m.axes[0].lambda, 2.5e-8);
  EXPECT_EQ(m.axes[1].lambda, 4e-8);
  EXPECT_EQ(m.axes[1].reference.start_time, 0.22);
  EXPECT_EQ(m.axes[1].reference.dwell, 0.25);  // [reference]'s, the axis gives none
  EXPECT_EQ(m.axes[0].feedback.num(), paper_feedback_controller().num());
  const MimoLoopModel model = mimo_loop_model(m);
  EXPECT_EQ(model.cff.size(), 6u);
  EXPECT_EQ(model.cff.names(model.axis_names),
            (std::vector<std::string>{"v[x,x]", "a[x,x]", "a[x,y]", "a[y,x]", "v[y,y]", "a[y,y]"}));
  ASSERT_TRUE(model.true_plant);
  EXPECT_EQ(model.true_plant->size(), 4u);
  EXPECT_FALSE(is_zero((*model.true_plant)[1]));  // coupled: P_xy != 0
  Eigen::VectorXd theta0(6);
  theta0 << 40.0, 22.0, 1.3976678, 1.3976678, 25.0, 14.0;
  EXPECT_EQ(mimo_theta0(m), theta0);
  const UpdateLimits limits = mimo_limits(m, c.limits);
  ASSERT_EQ(limits.min_step.size(), 6);
  EXPECT_EQ(limits.min_step[2], 2.0);
  EXPECT_EQ(limits.upper[2], 100.0);
  const MimoNoise noise = mimo_noise(c);
  EXPECT_EQ(noise.lambda, (std::vector<double>{2.5e-8, 4e-8}));
  EXPECT_EQ(noise.model, NoiseModel::kInverseSensitivity);
  const auto r = mimo_reference_signals(c);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].size(), 3000u);
  EXPECT_EQ(r[1][400], 0.0);      // y starts at 0.22 s
  EXPECT_LT(r[1][1000], -0.059);  // and is at -0.06 m between its moves (0.5 s)
}

TEST(MimoConfig, CouplingOffTunesTheDiagonalOnTheSameStage) {
  const RigConfig on = load_rig_config(kGantry);
  const RigConfig off = load_rig_config(kGantry, {"tuning.coupling=false"});
  const MimoLoopModel a = mimo_loop_model(*on.mimo), b = mimo_loop_model(*off.mimo);
  EXPECT_EQ(b.cff.names(b.axis_names),
            (std::vector<std::string>{"v[x,x]", "a[x,x]", "v[y,y]", "a[y,y]"}));
  EXPECT_TRUE(b.cff.diagonal());
  EXPECT_EQ(mimo_theta_init(*off.mimo).size(), 4);
  // The stage keeps its coupling.
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ((*a.true_plant)[i].num(), (*b.true_plant)[i].num());
    EXPECT_EQ((*a.true_plant)[i].den(), (*b.true_plant)[i].den());
  }
}

TEST(MimoConfig, TheThreeAxisFileLoads) {
  const RigConfig c = load_rig_config(kGantry3);
  ASSERT_TRUE(c.mimo);
  EXPECT_EQ(c.mimo->axis_names(), (std::vector<std::string>{"x", "y1", "y2"}));
  const MimoLoopModel model = mimo_loop_model(*c.mimo);
  EXPECT_EQ(model.cff.names(model.axis_names),
            (std::vector<std::string>{"v[x,x]", "a[x,x]", "a[y1,y1]", "a[y1,y2]", "a[y2,y2]",
                                      "a[y2,y1]"}));
  EXPECT_EQ(model.true_plant->size(), 9u);
  EXPECT_TRUE(is_zero((*model.true_plant)[1]));   // x square to the beam: P_x,y1 = 0
  EXPECT_FALSE(is_zero((*model.true_plant)[5]));  // P_y1,y2
  EXPECT_EQ(mimo_reference_signals(c).size(), 3u);
}

TEST(MimoConfig, AFileWithoutAxesIsReadAsBefore) {
  const RigConfig c = load_rig_config(default_config_path());
  EXPECT_FALSE(c.mimo);
  EXPECT_EQ(rig_config_values(c).count("axes"), 0u);
  EXPECT_EQ(rig_config_values(c)["tuning"].count("coupling"), 0u);
  EXPECT_THROW(require_one_axis(load_rig_config(kGantry), "ffrig-x"), ConfigError);
  EXPECT_NO_THROW(require_one_axis(c, "ffrig-x"));
}

TEST(MimoConfig, OneAxisIsTheOneAxisConfig) {
  // The paper's stage as one [[axes]] table and its entry.
  const RigConfig one = load_rig_config(kOneAxis);
  const RigConfig siso = single_axis_config(one);
  const RigConfig paper = load_rig_config(default_config_path());
  EXPECT_FALSE(siso.mimo);
  EXPECT_EQ(rig_config_values(siso), rig_config_values(paper));
  EXPECT_EQ(siso.estimator.diagnostics.expected_noise_rms,
            paper.estimator.diagnostics.expected_noise_rms);
  EXPECT_THROW(single_axis_config(paper), ConfigError);
}

TEST(MimoConfig, TwoAxesTakeARationalEntry) {
  // x <- x is B/A (theta = [theta_b; theta_a]), y's diagonal polynomial: the stage is
  // Cff(theta0)^-1 with the rational entry, in long double for the plant.
  const RigConfig c =
      parse_rig_config(two_axes(entry("x", "x", R"(functions = [{ name = "a", difference = 2 }]
denominator = [{ name = "d1", difference = 1 }]
theta0 = [22.0, 1e-5]
theta_init = [16.0, 0.0]
)") + diagonal_entry("y", 14.0, 10.0)),
                       "test.toml");
  ASSERT_TRUE(c.mimo);
  const CffStructure cff = mimo_cff(*c.mimo);
  EXPECT_TRUE(cff.rational());
  EXPECT_EQ(cff.names({"x", "y"}), (std::vector<std::string>{"a[x,x]", "d1[x,x]", "a[y,y]"}));
  EXPECT_EQ(mimo_theta0(*c.mimo), (Eigen::VectorXd(3) << 22.0, 1e-5, 14.0).finished());
  EXPECT_EQ(mimo_extended_plant(*c.mimo).size(), 4u);
  EXPECT_EQ(mimo_true_plant(*c.mimo).size(), 4u);
  // A denominator entry of the wrong size is named as for one axis.
  const std::string e =
      error_of(two_axes(entry("x", "x", R"(functions = [{ name = "a", difference = 2 }]
denominator = [{ name = "d1", difference = 1 }]
theta0 = [22.0]
theta_init = [16.0, 0.0]
)")));
  EXPECT_NE(e.find("[[feedforward]] x <- x theta0: has 1 entries, the entry's functions and "
                   "denominator 2"),
            std::string::npos)
      << e;
}

TEST(MimoConfig, RefusalsNameTheTableAndKey) {
  // An unknown axis name: the stage is n x n over the axes.
  std::string e = error_of(two_axes(entry("x", "z")));
  EXPECT_NE(e.find("test.toml:9:13: [[feedforward]] reference: unknown axis 'z' (the [[axes]]: x, "
                   "y); the stage is n x n"),
            std::string::npos)
      << e;
  // More than 8 axes.
  std::string nine;
  for (int a = 0; a < 9; ++a) nine += "[[axes]]\nname = \"a" + std::to_string(a) + "\"\n";
  e = error_of(nine);
  EXPECT_NE(e.find("test.toml:17:1: [[axes]]: 9 axes, more than 8"), std::string::npos) << e;
  // An axis named twice, an axis without a name, an unknown key of an axis.
  e = error_of("[[axes]]\nname = \"x\"\n[[axes]]\nname = \"x\"\n");
  EXPECT_NE(e.find("test.toml:4:8: [[axes]] #2 name: 'x' names two axes"), std::string::npos) << e;
  e = error_of("[[axes]]\nlambda = 1e-8\n");
  EXPECT_NE(e.find("test.toml:1:1: [[axes]] #1 name: required"), std::string::npos) << e;
  EXPECT_EQ(error_of(two_axes(kDiagonal)), "");
  e = error_of("[[axes]]\nname = \"x\"\nlamda = 1e-8\n");
  EXPECT_NE(e.find("test.toml:3:9: [[axes]] 'x' unknown key 'lamda'"), std::string::npos) << e;
  // Sizes of an entry's vectors.
  e = error_of(two_axes(entry(
      "x", "x", R"(functions = [{ name = "v", difference = 1 }, { name = "a", difference = 2 }]
theta0 = [22.0]
theta_init = [0.0, 16.0]
)")));
  EXPECT_NE(e.find("[[feedforward]] x <- x theta0: has 1 entries, the entry's functions 2"),
            std::string::npos)
      << e;
  // An entry given twice.
  e = error_of(two_axes(kDiagonal + diagonal_entry("y", 14.0, 10.0)));
  EXPECT_NE(e.find("[[feedforward]] y <- y reference: the entry of drive 'y' from reference 'y' "
                   "is given twice"),
            std::string::npos)
      << e;
  // theta_init outside the entry's bounds.
  e = error_of(two_axes(entry("x", "x", R"(functions = [{ name = "a", difference = 2 }]
theta0 = [22.0]
theta_init = [0.0]
lower = [0.0]
)")));
  EXPECT_NE(e.find("[[feedforward]] x <- x theta_init: "), std::string::npos) << e;
  // The one-axis keys the axes replace.
  e = error_of(two_axes(kDiagonal, "[tuning]\ntheta_init = [1.0, 2.0]\n"));
  EXPECT_NE(e.find("test.toml:2:14: [tuning] theta_init: a multi-axis stage ([[axes]]) gives it "
                   "per [[feedforward]] entry"),
            std::string::npos)
      << e;
  e = error_of(two_axes(kDiagonal, "[plant]\nform = \"paper_rounded\"\n"));
  EXPECT_NE(e.find("[plant] form: paper_rounded is the paper's one-axis stage"), std::string::npos)
      << e;
  // Multi-axis tables without [[axes]].
  e = error_of(kDiagonal);
  EXPECT_NE(e.find("[[feedforward]] is an entry of a multi-axis Cff: it needs [[axes]]"),
            std::string::npos)
      << e;
  e = error_of("[tuning]\ncoupling = false\n");
  EXPECT_NE(e.find("test.toml:2:12: [tuning] coupling: only for a multi-axis stage"),
            std::string::npos)
      << e;
}

TEST(MimoConfig, ACustomStageIsSquareOverTheAxes) {
  const std::string plant = R"(
[[plant.entries]]
output = "x"
input = "x"
num = [0.0, 1e-8]
den = [1.0, -2.0, 1.0]
)";
  const std::string custom = "[plant]\nform = \"custom\"\n";
  // y's row and column are empty.
  std::string e = error_of(two_axes(kDiagonal + plant, custom));
  EXPECT_NE(e.find("[[plant.entries]]: axis 'y' has no entry with output = 'y'"), std::string::npos)
      << e;
  e = error_of(two_axes(kDiagonal + plant + R"(
[[plant.entries]]
output = "y"
input = "y"
num = [0.0, 1e-8]
den = [1.0, -2.0, 1.0]
)",
                        custom));
  EXPECT_EQ(e, "");
  e = error_of(two_axes(kDiagonal, custom));
  EXPECT_NE(e.find("[plant] form: custom needs [[plant.entries]]"), std::string::npos) << e;
  e = error_of(two_axes(kDiagonal + plant));
  EXPECT_NE(e.find("[[plant.entries]]: only with [plant] form = \"custom\""), std::string::npos)
      << e;
  e = error_of(plant);
  EXPECT_NE(e.find("[plant] entries: [[plant.entries]] are the entries of a multi-axis stage"),
            std::string::npos)
      << e;
}

TEST(MimoConfig, TheKeysAreListed) {
  const std::string page = rig_config_reference();
  for (const char* key : {"### [[axes]]", "### [[feedforward]]", "### [[plant.entries]]",
                          "| `feedback_num` |", "| `drive` |", "| `coupling` |", "| `entries` |"})
    EXPECT_NE(page.find(key), std::string::npos) << key;
  const nlohmann::json v = rig_config_values(load_rig_config(kGantry));
  EXPECT_EQ(v["axes"][1]["name"], "y");
  EXPECT_EQ(v["feedforward"][1]["reference"], "y");
  EXPECT_EQ(v["tuning"]["coupling"], true);
}

}  // namespace
}  // namespace ffrig
