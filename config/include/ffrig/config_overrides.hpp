// Command-line changes to the rig's TOML file: `--set section.key=value`, repeatable, in every
// program that takes --config. An override replaces (or adds) one key before the file is
// validated, so it is checked exactly as the file is, and every error about it names it
// ("--set tuning.method=\"pro\": [tuning] method: unknown method ...").
#pragma once

#include <string>
#include <vector>

#include <toml++/toml.h>

namespace ffrig {

/// Applies "section.key=value" overrides to `root` in order (a later one wins). The value is
/// TOML (strings in quotes: tuning.method="m1"; numbers, booleans and arrays as in the file);
/// `section` may be dotted for a nested table. The nodes it inserts carry the override as their
/// source, so that errors about them (toml_where) name the override instead of the file.
/// @throws ConfigError naming the override if it is not of that form or its value is not TOML.
void apply_overrides(toml::table& root, const std::vector<std::string>& overrides);

/// parse_toml_file(path) with `overrides` applied.
toml::table load_toml_with_overrides(const std::string& path,
                                     const std::vector<std::string>& overrides);

/// The table as a TOML document (exact: numbers are written so that they read back bit for bit).
std::string to_toml_text(const toml::table& root);

/// Prefix of the source name of an overridden node ("--set section.key=value").
inline constexpr const char* kOverrideSource = "--set ";

}  // namespace ffrig
