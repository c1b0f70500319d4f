// The reader of a multi-axis stage's tables ([[axes]], [[feedforward]], [[plant.entries]]) into
// RigConfig::mimo, for the rig's loader (config_file.cpp).
#pragma once

#include <set>
#include <string>

#include <toml++/toml.h>

#include "ffrig/rig_config.hpp"

namespace ffrig {

/// The top-level arrays of tables a multi-axis stage adds.
inline const std::set<std::string> kMimoSections = {"axes", "feedforward"};

/// After the core sections: reads [[axes]], [[feedforward]] and [[plant.entries]] into
/// `c.mimo` (emplaced by the loader when the file has [[axes]]); refuses them without
/// [[axes]], and the one-axis keys the axes replace with them. Errors name file, line, table
/// and key ("gantry.toml:31:1: [[feedforward]] y <- x: theta0: has 1 entries, functions 2").
void read_mimo_sections(const toml::table& root, const std::string& source, RigConfig& c);

}  // namespace ffrig
