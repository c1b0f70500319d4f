// The keys of the rig's core config sections ([rig] to [limits]), each described once: name,
// type, unit, meaning, how the loader reads it into a RigConfig and its value in effect. The
// loader (config_file.cpp), `ffrig-config --json`, the Python module's Config.values and the
// reference page (`ffrig-config --keys`, docs/generated/config_keys.md) all come from this
// table, so a new key is one entry in config_keys.cpp (docs/developing.md, "A new config key").
// The process sections ([lcm], [controller], ...) have a table of their own in the same form
// (rig/process_keys.hpp).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "ffrig/rig_config.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig {

/// One key of a section, read into a `Config` (RigConfig here, rig::ProcessSettings in
/// rig/process_keys.hpp).
template <class Config>
struct KeyInfo {
  const char* name;
  /// as the reference page writes it ("number", "array of numbers", ...); null: a removed key,
  /// refused with its reason by `read` and not listed
  const char* type;
  const char* unit;     ///< SI unit of the value, "" where it has none
  const char* meaning;  ///< one line for the reference page
  /// Reads the key from its section into the config; an absent key keeps the config's value.
  /// Errors name file, line, section and key (TomlSection). Null for the second key of a pair
  /// that the first one's reader reads with it (num and den of a transfer function).
  void (*read)(TomlSection& section, Config& config);
  /// The value in effect; null where the key does not apply (a custom plant's num under
  /// another form, no weighting given).
  nlohmann::json (*value)(const Config& config);
};
/// One key of a core section.
using ConfigKeyInfo = KeyInfo<RigConfig>;

/// One core section: its keys in reading order (an error names the first bad key in it).
struct ConfigSectionInfo {
  const char* name;
  const char* meaning;
  std::vector<ConfigKeyInfo> keys;
  /// After its keys are read, before unknown keys are refused: checks across the keys and the
  /// values derived from them (null: none).
  void (*finish)(TomlSection& section, RigConfig& config);
};

/// The core sections, in the order the loader reads them (later sections use earlier values:
/// the default basis follows [rig] Ts, [tuning]'s defaults follow [noise] model).
const std::vector<ConfigSectionInfo>& rig_config_sections();

/// {"rig": {"Ts": 0.0005, ...}, "basis": {...}, ...}: every key's value in effect (keys whose
/// value is null left out), as a config file would give it.
nlohmann::json rig_config_values(const RigConfig& config);

/// The reference page (Markdown): per section a table of each key's type, default (the value
/// of a file without the key), unit and meaning; then the multi-axis tables
/// (mimo_config_reference).
std::string rig_config_reference();

/// The reference of a multi-axis stage's tables: [[axes]], [[feedforward]], [[plant.entries]].
std::string mimo_config_reference();
/// {"axes": [...], "feedforward": [...], "plant_entries": [...]}: the multi-axis tables' values
/// in effect (each axis's defaults filled in), as rig_config_values adds them.
nlohmann::json mimo_config_values(const MimoConfig& m);

/// One row of a section's reference table.
struct ConfigReferenceRow {
  const char* name;
  const char* type;
  std::string shown;  ///< the default, as JSON ("(none)" where there is none)
  const char* unit;
  const char* meaning;
};
/// "### [name]", its meaning and the table of its keys (Markdown).
std::string config_reference_section(const char* name, const char* meaning,
                                     const std::vector<ConfigReferenceRow>& rows);

/// A key table's sections (each with name, meaning and keys) as the reference page shows them,
/// the defaults taken from `defaults`; removed keys left out.
template <class Sections, class Config>
std::string config_reference(const Sections& sections, const Config& defaults) {
  std::string out;
  for (const auto& section : sections) {
    std::vector<ConfigReferenceRow> rows;
    for (const auto& key : section.keys) {
      if (!key.type) continue;
      const nlohmann::json v = key.value(defaults);
      rows.push_back(
          {key.name, key.type, v.is_null() ? "(none)" : v.dump(), key.unit, key.meaning});
    }
    out += config_reference_section(section.name, section.meaning, rows);
  }
  return out;
}

/// {section: {key: value}} of a key table's sections for `config` (keys whose value is null
/// left out).
template <class Sections, class Config>
nlohmann::json config_values(const Sections& sections, const Config& config) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& section : sections) {
    nlohmann::json& values = out[section.name] = nlohmann::json::object();
    for (const auto& key : section.keys)
      if (nlohmann::json v = key.value(config); !v.is_null()) values[key.name] = std::move(v);
  }
  return out;
}

}  // namespace ffrig
