// Where each value of a merged config came from. A session's rig.toml is the user's file with
// the overrides applied, written out anew (to_toml_text), so its lines are not the user's; an
// error a process reports at "rig.toml:37:8" is mapped back with this table to the user's
// "stage.toml:36:8" (or to the --set that gave the value) by scripts/rig.
#pragma once

#include <toml++/toml.h>

#include <string>
#include <vector>

namespace ffrig {

struct TomlOrigin {
  std::int64_t line = 0, column = 0;  ///< of the node in the written text (1-based)
  std::string from;                   ///< "FILE:LINE:COL" or "--set section.key=value"
};

/// For every node of `merged` (tables, keys' values, array elements): its place in `text`
/// (to_toml_text(merged), parsed again) and its source in `merged` (toml_where(source, ...)).
/// Nodes without a known source are left out.
std::vector<TomlOrigin> toml_origins(const toml::table& merged, const std::string& source,
                                     const std::string& text);

}  // namespace ffrig
