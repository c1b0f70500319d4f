// One [section] of the rig's TOML file, read strictly: typed getters keep the caller's default
// for an absent key, check ranges and choices, remember which keys were read, and report the
// rest as unknown. Every error names file, line, column, section and key. Shared by the core
// loader (config_file.cpp) and the processes' sections (rig/src/settings.cpp).
#pragma once

#include <toml++/toml.h>
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// "FILE:LINE:COL" of a node, or FILE where the region is unknown.
std::string toml_where(const std::string& source, const toml::source_region& region);

/// [bytes] A config file larger than this is refused unread (the paper's is ~10 kB).
inline constexpr std::int64_t kMaxConfigBytes = std::int64_t{16} << 20;

/// Parses TOML text; `source` names it in errors. A text nested deeper than kMaxTomlDepth
/// (toml_depth.hpp) is refused before it is parsed.
/// @throws ConfigError "SOURCE:LINE:COL: ..." (or "SOURCE:LINE: nested deeper ...").
toml::table parse_toml_text(const std::string& text, const std::string& source);
/// Parses a TOML file, opened as a regular file (regular_file.hpp: a FIFO, a folder or a
/// device is refused with what it is). @throws ConfigError naming the file (unreadable, too
/// deep, or where the syntax fails).
toml::table parse_toml_file(const std::string& path);

class TomlSection {
 public:
  /// @throws ConfigError if `name` exists but is not a table.
  TomlSection(const toml::table& root, std::string name, std::string source);
  /// One table of an array of tables ([[axes]]); `label` names it in errors ("[[axes]] 'x'").
  static TomlSection element(const toml::table& table, std::string label, std::string source);
  /// Names the table anew in later errors (once its name key is read).
  void relabel(std::string label) { label_ = std::move(label); }

  [[noreturn]] void fail(const toml::node& node, const std::string& message) const;
  /// Fails at the key's node, or at the section if the key is absent.
  [[noreturn]] void fail_key(const std::string& key, const std::string& message) const;

  /// The key's node (nullptr if absent); marks it as read.
  const toml::node* get(const std::string& key);

  void number(const std::string& key, double& out,
              double min = -std::numeric_limits<double>::infinity(),
              double max = std::numeric_limits<double>::infinity());
  template <typename Int>
  void integer(const std::string& key, Int& out,
               std::int64_t min = std::numeric_limits<std::int64_t>::min(),
               std::int64_t max = std::numeric_limits<std::int64_t>::max()) {
    std::int64_t v = static_cast<std::int64_t>(out);
    if (std::is_unsigned<Int>::value && min < 0) min = 0;
    if (read_integer(key, v, min, max)) out = static_cast<Int>(v);
  }
  void boolean(const std::string& key, bool& out);
  /// A string, optionally one of `choices`; returns its node (for later errors) or nullptr.
  const toml::node* string(const std::string& key, std::string& out,
                           const std::vector<std::string>& choices = {});
  /// An array of strings, each one of `choices` (if given).
  void strings(const std::string& key, std::vector<std::string>& out,
               const std::vector<std::string>& choices = {});
  /// An array of numbers; returns false (and leaves `out`) if absent.
  bool numbers(const std::string& key, std::vector<double>& out);
  void vector(const std::string& key, Eigen::VectorXd& out);
  void polynomial(const std::string& key, Polynomial& out);
  /// A rational filter given as num_key / den_key; absent keys keep `out`'s.
  void transfer_function(const std::string& num_key, const std::string& den_key,
                         TransferFunction& out);

  /// @throws ConfigError naming the first key nobody read.
  void check_no_unknown_keys() const;
  const toml::table* table() const { return table_; }
  const std::string& source() const { return source_; }

 private:
  TomlSection() = default;
  bool read_integer(const std::string& key, std::int64_t& out, std::int64_t min, std::int64_t max);

  std::string name_;
  std::string label_;     // "[name]", or an element's label
  bool element_ = false;  // a table of an array of tables
  std::string source_;
  const toml::table* table_ = nullptr;
  std::set<std::string> used_;
};

}  // namespace ffrig
