// The rig's one TOML file (see config/paper.toml, annotated) read into a RigConfig. Unknown
// keys are errors, so a typo never silently falls back to a default. Sections that belong to
// the processes ([controller], [logger], [tuner], [lcm], [study]) are left to their readers.
#pragma once

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "ffrig/rig_config.hpp"

namespace ffrig {

/// The shipped default, the paper's setup: config/paper.toml, found in the data folder
/// (install_layout.hpp) as share/ffrig/paper.toml.
std::string default_config_path();

/// Reads and validates a config file, with --set `overrides` (config_overrides.hpp) applied
/// first. @throws ConfigError "FILE:LINE:COL: [section] key: ..." (or "--set ...: ...").
RigConfig load_rig_config(const std::string& path, const std::vector<std::string>& overrides = {});
/// The same from TOML text; `source` names it in errors.
RigConfig parse_rig_config(const std::string& text, const std::string& source);
/// The same from a parsed file (for readers of the process sections, which parse it once).
RigConfig rig_config_from_toml(const toml::table& root, const std::string& source);

}  // namespace ffrig
