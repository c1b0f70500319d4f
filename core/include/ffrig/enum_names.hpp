// An enum's names as one table: the name printed for a value, the value parsed from a name and
// the list of valid names in an error message all come from the same rows, so a spelling cannot
// differ between them. A table per enum stands beside the enum's *_name function.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ffrig/errors.hpp"

namespace ffrig {

template <class Enum>
struct EnumName {
  Enum value;
  const char* name;
};

/// The name of `value` in `table`; `fallback` for a value no row holds (a cast from a bad int).
template <class Enum, std::size_t N>
constexpr const char* name_in(const EnumName<Enum> (&table)[N], Enum value,
                              const char* fallback = "?") {
  for (const EnumName<Enum>& row : table)
    if (row.value == value) return row.name;
  return fallback;
}

/// Every name of `table`, in its order (e.g. a TomlSection's choices).
template <class Enum, std::size_t N>
std::vector<std::string> names_in(const EnumName<Enum> (&table)[N]) {
  std::vector<std::string> names;
  for (const EnumName<Enum>& row : table) names.emplace_back(row.name);
  return names;
}

/// The value named `name` in `table`.
/// @throws ConfigError "unknown <what> '<name>' (valid: a, b, c)".
template <class Enum, std::size_t N>
Enum parse_in(const EnumName<Enum> (&table)[N], const std::string& name, const char* what) {
  std::string valid;
  for (const EnumName<Enum>& row : table) {
    if (name == row.name) return row.value;
    valid += (valid.empty() ? "" : ", ") + std::string(row.name);
  }
  throw ConfigError("unknown " + std::string(what) + " '" + name + "' (valid: " + valid + ")");
}

}  // namespace ffrig
