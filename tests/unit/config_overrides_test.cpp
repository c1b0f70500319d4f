// --set section.key=value: applied before validation, checked as the file is, errors name it.
#include "ffrig/config_overrides.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "error_message.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig {
namespace {

std::string error_of(const std::vector<std::string>& overrides) {
  return test::error_message<ConfigError>(
      [&] { rig::load_config(default_config_path(), overrides); });
}

TEST(ConfigOverrides, ReplaceAndAddKeysOfTheFile) {
  const rig::LoadedConfig base = rig::load_config(default_config_path());
  const rig::LoadedConfig c = rig::load_config(
      default_config_path(),
      {"rig.tasks=3", "rig.seed=77", "tuning.method=\"m1\"", "tuning.theta_init=[20.0, 2e-5]",
       "controller.clock=\"realtime\"", "lcm.session_id=\"00ff\"", "rig.tasks=5"});
  EXPECT_EQ(c.rig.tasks, 5u);  // the later override wins
  EXPECT_EQ(c.rig.seed, 77);
  EXPECT_EQ(c.rig.estimator.method, parse_method("m1"));
  ASSERT_EQ(c.rig.theta_init.size(), 2);
  EXPECT_EQ(c.rig.theta_init[0], 20.0);
  EXPECT_EQ(c.rig.theta_init[1], 2e-5);
  EXPECT_EQ(c.process.controller.clock, rig::ClockMode::kRealtime);
  EXPECT_EQ(c.process.lcm.session_id, "00ff");
  EXPECT_EQ(c.rig.samples, base.rig.samples);  // untouched keys stay
  EXPECT_NE(base.rig.tasks, 5u);
}

TEST(ConfigOverrides, ASectionTheFileLacksIsAdded) {
  const std::string path = testing::TempDir() + "/ffrig_override_minimal.toml";
  {
    std::ofstream f(path);
    f << "[rig]\ntasks = 2\n";
  }
  const rig::LoadedConfig c =
      rig::load_config(path, {"logger.dir=\"/tmp/x\"", "plant.theta0=[21.5, 2.5e-5]"});
  EXPECT_EQ(c.process.logger.dir, "/tmp/x");
  EXPECT_EQ(c.rig.theta0[0], 21.5);
  EXPECT_EQ(c.rig.tasks, 2u);
  std::remove(path.c_str());
}

TEST(ConfigOverrides, ValidationErrorsNameTheOverride) {
  EXPECT_EQ(error_of({"rig.tasks=\"eight\""})
                .rfind("--set rig.tasks=\"eight\": [rig] tasks: "
                       "expected an integer",
                       0),
            0u)
      << error_of({"rig.tasks=\"eight\""});
  const std::string unknown = error_of({"rig.taks=3"});
  EXPECT_EQ(unknown.rfind("--set rig.taks=3: [rig] unknown key 'taks'", 0), 0u) << unknown;
  const std::string method = error_of({"tuning.method=\"pro\""});
  EXPECT_EQ(method.rfind("--set tuning.method=\"pro\": [tuning] method:", 0), 0u) << method;
  const std::string range = error_of({"tuning.stop_level=2.0"});
  EXPECT_EQ(range.rfind("--set tuning.stop_level=2.0:", 0), 0u) << range;
  const std::string section = error_of({"nosuch.key=1"});
  EXPECT_NE(section.find("--set nosuch.key=1"), std::string::npos) << section;
  EXPECT_NE(section.find("unknown section [nosuch]"), std::string::npos) << section;
}

TEST(ConfigOverrides, MalformedOverridesAreNamed) {
  EXPECT_EQ(error_of({"rig.tasks"}), "--set rig.tasks: expected section.key=value");
  EXPECT_NE(error_of({"tasks=3"}).find("--set tasks=3: expected section.key=value"),
            std::string::npos);
  const std::string bare = error_of({"tuning.method=m1"});
  EXPECT_EQ(bare.rfind("--set tuning.method=m1: the value is not TOML", 0), 0u) << bare;
  EXPECT_NE(bare.find("tuning.method=\"m1\""), std::string::npos) << bare;
  EXPECT_NE(error_of({"rig.tasks=3\n[lcm]\nurl=\"x\""}).find("one line"), std::string::npos);
  EXPECT_NE(error_of({"rig.tasks=3 4"}).find("--set rig.tasks=3 4: the value is not TOML"),
            std::string::npos);
  EXPECT_NE(error_of({"r ig.tasks=3"}).find("is not a key"), std::string::npos);
  EXPECT_NE(error_of({"rig.Ts.x=1"}).find("[Ts] is not a table"), std::string::npos);
}

TEST(ConfigOverrides, TheMergedFileReadsBackBitForBit) {
  // What scripts/rig writes as a session's rig.toml: the file with the overrides, as TOML.
  toml::table root = load_toml_with_overrides(default_config_path(),
                                              {"plant.theta0=[22.000000000000004, 3.1e-5]"});
  const std::string path = testing::TempDir() + "/ffrig_override_merged.toml";
  {
    std::ofstream f(path);
    f << to_toml_text(root);
  }
  const rig::LoadedConfig a = rig::load_config(path);
  const rig::LoadedConfig b =
      rig::load_config(default_config_path(), {"plant.theta0=[22.000000000000004, 3.1e-5]"});
  EXPECT_EQ(a.rig.theta0, b.rig.theta0);
  EXPECT_EQ(a.rig.theta0[0], 22.000000000000004);
  EXPECT_EQ(a.rig.Ts, b.rig.Ts);
  EXPECT_EQ(a.rig.reference.moves, b.rig.reference.moves);
  EXPECT_EQ(a.process.lcm.url, b.process.lcm.url);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ffrig
