// The key table (config_keys.hpp): every key it lists is read by the loader (a value of the
// wrong kind is refused by name), its values read back as the same config, and the shipped
// config/paper.toml shows exactly its keys with their defaults.
#include "ffrig/config_keys.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "paper_toml_keys.hpp"

namespace ffrig {
namespace {

using Json = nlohmann::json;

void put(toml::table& t, const std::string& key, const Json& v);

toml::array to_array(const Json& a) {
  toml::array out;
  for (const Json& v : a) {
    if (v.is_object()) {
      toml::table t;
      for (const auto& [k, x] : v.items()) put(t, k, x);
      out.push_back(std::move(t));
    } else if (v.is_array()) {
      out.push_back(to_array(v));
    } else if (v.is_string()) {
      out.push_back(v.get<std::string>());
    } else if (v.is_number_float()) {
      out.push_back(v.get<double>());
    } else {
      out.push_back(v.get<std::int64_t>());
    }
  }
  return out;
}

// A value of rig_config_values as the TOML value a file would give.
void put(toml::table& t, const std::string& key, const Json& v) {
  if (v.is_boolean())
    t.insert_or_assign(key, v.get<bool>());
  else if (v.is_number_float())
    t.insert_or_assign(key, v.get<double>());
  else if (v.is_number())
    t.insert_or_assign(key, v.get<std::int64_t>());
  else if (v.is_string())
    t.insert_or_assign(key, v.get<std::string>());
  else if (v.is_array())
    t.insert_or_assign(key, to_array(v));
}

toml::table file_of(const Json& values) {
  toml::table root;
  for (const auto& [section, keys] : values.items()) {
    toml::table s;
    for (const auto& [k, v] : keys.items()) put(s, k, v);
    root.insert_or_assign(section, std::move(s));
  }
  return root;
}

TEST(ConfigKeys, TheValuesOfEveryKeyReadBackAsTheSameConfig) {
  const Json defaults = rig_config_values(parse_rig_config("", "<empty>"));
  EXPECT_EQ(rig_config_values(rig_config_from_toml(file_of(defaults), "<values>")), defaults);
  // Keys that only apply to other choices: a custom plant, a weighting, signs, coloured noise.
  const RigConfig other = parse_rig_config(R"(
[basis]
functions = [{ name = "v", difference = 1, unit = "N s/m" }, { name = "c", coefficients = [2.0, -1.0] }]
[plant]
form = "custom"
num = [0.0, 1e-6]
den = [1.0, -1.2, 0.3]
theta0 = [1.0, 2.0]
[noise]
model = "coloured"
h_num = [1.0, 0.5]
h_den = [1.0, -0.5]
[tuning]
theta_init = [1.5, 2.5]
weighting = [[2.0, 0.1], [0.1, 1.0]]
[limits]
sign = ["positive", "any"]
)",
                                           "<other>");
  const Json values = rig_config_values(other);
  EXPECT_EQ(values["plant"]["form"], "custom");
  EXPECT_EQ(values["basis"]["functions"][1]["unit"], "N/m");  // derived: no zero at q = 1
  EXPECT_EQ(rig_config_values(rig_config_from_toml(file_of(values), "<values>")), values);
}

TEST(ConfigKeys, EveryKeyIsReadAndAWrongKindIsRefusedByName) {
  for (const ConfigSectionInfo& section : rig_config_sections())
    for (const ConfigKeyInfo& key : section.keys) {
      const std::string text =
          fmt::format("[{}]\n{} = {{ not = \"a value\" }}\n", section.name, key.name);
      try {
        parse_rig_config(text, "f.toml");
        ADD_FAILURE() << text << "was accepted";
      } catch (const ConfigError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(fmt::format("[{}] {}", section.name, key.name)), std::string::npos)
            << what;
        EXPECT_EQ(what.find("unknown key"), std::string::npos) << what;
      }
    }
}

TEST(ConfigKeys, PaperTomlShowsEveryKeyWithItsDefault) {
  const auto shown = paper_toml_keys();
  for (const ConfigSectionInfo& section : rig_config_sections()) {
    std::set<std::string> listed;
    for (const ConfigKeyInfo& key : section.keys) listed.insert(key.name);
    // [plant] num and den are shown in a comment's prose ("custom: num = [...]").
    // [plant] entries too ("[[plant.entries]] {output, input, num, den}").
    if (std::string(section.name) == "plant")
      listed.erase("num"), listed.erase("den"), listed.erase("entries");
    // [noise] h_num and h_den likewise ("coloured: v = H eps with h_num / h_den").
    if (std::string(section.name) == "noise") listed.erase("h_num"), listed.erase("h_den");
    ASSERT_TRUE(shown.count(section.name)) << section.name;
    EXPECT_EQ(shown.at(section.name), listed) << "[" << section.name << "]";
  }
  EXPECT_EQ(rig_config_values(load_rig_config(default_config_path())),
            rig_config_values(parse_rig_config("", "<empty>")));
}

TEST(ConfigKeys, TheReferenceHasARowPerKey) {
  const std::string page = rig_config_reference();
  for (const ConfigSectionInfo& section : rig_config_sections()) {
    EXPECT_NE(page.find(fmt::format("### [{}]", section.name)), std::string::npos);
    for (const ConfigKeyInfo& key : section.keys)
      EXPECT_NE(page.find(fmt::format("| `{}` |", key.name)), std::string::npos) << key.name;
  }
  EXPECT_NE(page.find("| `Ts` | number | `0.0005` | s | sample time |"), std::string::npos) << page;
}

}  // namespace
}  // namespace ffrig
