#include "ffrig/config_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "ffrig/config_keys.hpp"
#include "ffrig/config_location.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/install_layout.hpp"
#include "mimo_config_file.hpp"

namespace ffrig {
namespace {

// Sections read by the processes themselves, not by the core loader.
const std::set<std::string> kProcessSections = {"controller", "logger", "tuner",
                                                "lcm",        "study",  "plant_sim"};

RigConfig from_table(const toml::table& root, const std::string& source) {
  RigConfig c = paper_setup();
  const std::vector<ConfigSectionInfo>& sections = rig_config_sections();
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    const bool core = std::any_of(sections.begin(), sections.end(),
                                  [&](const ConfigSectionInfo& s) { return key == s.name; });
    if (!core && !kProcessSections.count(key) && !kMimoSections.count(key))
      throw ConfigError(
          fmt::format("{}: unknown section [{}]", toml_where(source, v.source()), key));
  }
  // [[axes]] makes it a multi-axis stage: the core sections' readers know it from the start (some
  // keys change their meaning or are refused), the axes themselves are read after them (their
  // defaults are the core sections' values).
  if (root.get("axes")) c.mimo.emplace();
  // Each section's keys in the table's order (config_keys.cpp), then its checks across them.
  for (const ConfigSectionInfo& info : sections) {
    TomlSection section(root, info.name, source);
    for (const ConfigKeyInfo& key : info.keys)
      if (key.read) key.read(section, c);
    if (info.finish) info.finish(section, c);
    section.check_no_unknown_keys();
  }
  read_mimo_sections(root, source, c);

  try {
    validate(c);
  } catch (const MisconfiguredKey& e) {
    throw ConfigError(where_in_config(root, source, e.keys()) + ": " + e.what());
  } catch (const ConfigError& e) {
    throw ConfigError(source + ": " + e.what());
  }
  return c;
}

}  // namespace

std::string default_config_path() { return data_dir() + "/paper.toml"; }

RigConfig parse_rig_config(const std::string& text, const std::string& source) {
  return from_table(parse_toml_text(text, source), source);
}

RigConfig load_rig_config(const std::string& path, const std::vector<std::string>& overrides) {
  return from_table(load_toml_with_overrides(path, overrides), path);
}

RigConfig rig_config_from_toml(const toml::table& root, const std::string& source) {
  return from_table(root, source);
}

}  // namespace ffrig
