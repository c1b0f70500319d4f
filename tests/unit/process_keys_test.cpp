// The process sections' key table (rig/process_keys.hpp), as config_keys_test.cpp checks the
// core one: paper.toml shows every key with its default, the reference has its row, and the
// loader reads the keys and refuses a removed key, an unknown one and a priority above the
// loop's, naming the file.
#include "ffrig/rig/process_keys.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "paper_toml_keys.hpp"

namespace ffrig {
namespace {

TEST(ProcessKeys, PaperTomlShowsEveryKeyWithItsDefault) {
  const auto shown = paper_toml_keys();
  for (const rig::ProcessSectionInfo& section : rig::process_sections()) {
    std::set<std::string> listed;
    for (const rig::ProcessKeyInfo& key : section.keys)
      if (key.type) listed.insert(key.name);  // a removed key is not shown
    ASSERT_TRUE(shown.count(section.name)) << section.name;
    EXPECT_EQ(shown.at(section.name), listed) << "[" << section.name << "]";
  }
  EXPECT_EQ(rig::process_values(rig::load_config(default_config_path()).process),
            rig::process_values(rig::parse_process_settings("", "<empty>")));
}

TEST(ProcessKeys, TheReferenceHasARowPerKeyAndTheLoaderReadsThem) {
  const std::string page = rig::process_reference();
  for (const rig::ProcessSectionInfo& section : rig::process_sections()) {
    EXPECT_NE(page.find(fmt::format("### [{}]", section.name)), std::string::npos);
    for (const rig::ProcessKeyInfo& key : section.keys)
      EXPECT_EQ(page.find(fmt::format("| `{}` |", key.name)) != std::string::npos,
                key.type != nullptr)
          << key.name;
  }
  EXPECT_NE(page.find("| `plant_timeout` | number | `0.5` | s |"), std::string::npos) << page;
  const rig::ProcessSettings p = rig::parse_process_settings(
      "[controller]\nclock = \"realtime\"\n[plant_sim]\nlose_y_at = [7]\n", "t.toml");
  EXPECT_EQ(rig::process_values(p)["controller"]["clock"], "realtime");
  EXPECT_EQ(p.plant_sim.lose_y_at, (std::vector<std::int64_t>{7}));
  const rig::ProcessSettings f = rig::parse_process_settings(
      "[plant_sim]\nfault_tasks = [2, 0]\nfault_axes = [\"y\"]\n", "t.toml");
  EXPECT_EQ(f.plant_sim.fault_tasks, (std::vector<std::int64_t>{2, 0}));
  EXPECT_EQ(f.plant_sim.fault_axes, (std::vector<std::string>{"y"}));
  try {
    rig::parse_process_settings("[plant_sim]\nfault_tasks = [1.5]\n", "t.toml");
    ADD_FAILURE() << "fault_tasks = [1.5]";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("fault_tasks: 1.5 is not a task id >= 0"),
              std::string::npos)
        << e.what();
  }
  for (const char* bad : {"[controller]\nmax_overruns = 3\n", "[tuner]\nvrify_checksum = 1\n",
                          "[logger]\nrealtime_priority = 90\n"}) {
    try {
      rig::parse_process_settings(bad, "t.toml");
      ADD_FAILURE() << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("t.toml:"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace ffrig
