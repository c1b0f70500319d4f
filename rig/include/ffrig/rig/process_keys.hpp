// The keys of the rig's process sections ([lcm], [controller], [logger], [tuner], [plant_sim]),
// each described once, as config_keys.hpp describes the core sections: name, type, unit,
// meaning, how the loader reads it into ProcessSettings and its value in effect. The loader
// (settings.cpp), `ffrig-config --json` and the reference page (`ffrig-config --keys`,
// docs/generated/config_keys.md) all come from this table, so a new process key is one entry in
// process_keys.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "ffrig/config_keys.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig::rig {

/// One key of a process section (config_keys.hpp's KeyInfo; type null: a removed key).
using ProcessKeyInfo = KeyInfo<ProcessSettings>;

struct ProcessSectionInfo {
  const char* name;
  const char* meaning;
  std::vector<ProcessKeyInfo> keys;  ///< in reading order
};

/// The process sections, in the order the loader reads them.
const std::vector<ProcessSectionInfo>& process_sections();

/// {"lcm": {"url": ..., ...}, "controller": {...}, ...}: every key's value in effect.
nlohmann::json process_values(const ProcessSettings& settings);

/// The reference page's part for the process sections (Markdown, as rig_config_reference).
std::string process_reference();

}  // namespace ffrig::rig
