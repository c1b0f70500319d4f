// A bound on how deep a TOML text nests, checked on the text before toml++ parses it. toml++
// recurses once per level of a dotted key, table or array (in the parser and in the tree's
// destructor): a 62 kB file `a.a.a.…=1` (~31,000 levels) overflows the stack (SIGSEGV) in every
// program that reads a config. A config needs a handful of levels.
#pragma once

#include <cstddef>
#include <string>

namespace ffrig {

/// Levels a config may nest: table header segments + dotted key segments + open arrays and
/// inline tables, counted where a key or value is.
inline constexpr std::size_t kMaxTomlDepth = 64;

/// "" if `text` nests at most `max_depth` levels, else "SOURCE:LINE: ..." naming the line where
/// it first goes deeper. Strings (basic, literal, multi-line) and comments are skipped, so their
/// dots and brackets do not count. Linear in the text, no allocation beyond the message; a text
/// that is not TOML is left for the parser to name.
std::string toml_depth_problem(const std::string& text, const std::string& source,
                               std::size_t max_depth = kMaxTomlDepth);

}  // namespace ffrig
