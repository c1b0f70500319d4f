// The reader of a list of basis functions ([basis] functions / denominator, a [[feedforward]]
// entry's functions): shared by config_keys.cpp and mimo_config_file.cpp.
#pragma once

#include <string>
#include <vector>

#include <toml++/toml.h>

#include "ffrig/basis.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig {

/// The entries of `key` (node `n` of section `s`): {name, difference} or {name, coefficients},
/// each with an optional unit. A denominator's `difference = n` is delta^n without its constant
/// term (denominator_difference, basis.hpp). Errors name the file, line and key.
std::vector<BasisFunction> read_basis_list(TomlSection& s, const toml::node& n,
                                           const std::string& key, double Ts);

}  // namespace ffrig
