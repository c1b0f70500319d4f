#include "ffrig/toml_section.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>

#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/regular_file.hpp"
#include "ffrig/toml_depth.hpp"

namespace ffrig {

std::string toml_where(const std::string& source, const toml::source_region& region) {
  // A node a --set override put there is named by the override, not by the file.
  if (region.path && region.path->rfind(kOverrideSource, 0) == 0) return *region.path;
  if (region.begin.line == 0) return source;
  return fmt::format("{}:{}:{}", source, region.begin.line, region.begin.column);
}

toml::table parse_toml_text(const std::string& text, const std::string& source) {
  // Before toml++ sees it: its recursion (parser and destructor) overflows the stack on a
  // deep enough dotted key, table or array (toml_depth.hpp).
  if (const std::string deep = toml_depth_problem(text, source); !deep.empty())
    throw ConfigError(deep);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}: {}", toml_where(source, e.source()), e.description()));
  }
}

toml::table parse_toml_file(const std::string& path) {
  std::string text;
  try {
    text = read_regular_file(path, kMaxConfigBytes);
  } catch (const FileError& e) {
    throw ConfigError(fmt::format("{}: cannot read config file: {}", path, e.reason()));
  }
  return parse_toml_text(text, path);
}

TomlSection::TomlSection(const toml::table& root, std::string name, std::string source)
    : name_(std::move(name)), label_("[" + name_ + "]"), source_(std::move(source)) {
  if (const toml::node* n = root.get(name_)) {
    table_ = n->as_table();
    if (!table_) fail(*n, "must be a table");
  }
}

TomlSection TomlSection::element(const toml::table& table, std::string label, std::string source) {
  TomlSection s;
  s.name_ = label;
  s.label_ = std::move(label);
  s.source_ = std::move(source);
  s.table_ = &table;
  s.element_ = true;
  return s;
}

void TomlSection::fail(const toml::node& node, const std::string& message) const {
  throw ConfigError(fmt::format("{}: {} {}", toml_where(source_, node.source()), label_, message));
}

void TomlSection::fail_key(const std::string& key, const std::string& message) const {
  const toml::node* n = table_ ? table_->get(key) : nullptr;
  if (n) fail(*n, key + ": " + message);
  // An element is its own table: without the key, its place is the table's.
  if (element_ && table_->source().begin.line != 0) fail(*table_, key + ": " + message);
  throw ConfigError(fmt::format("{}: {} {}: {}", source_, label_, key, message));
}

const toml::node* TomlSection::get(const std::string& key) {
  used_.insert(key);
  return table_ ? table_->get(key) : nullptr;
}

void TomlSection::number(const std::string& key, double& out, double min, double max) {
  if (const toml::node* n = get(key)) {
    auto v = n->value<double>();
    if (!v) fail(*n, key + ": expected a number");
    if (!(*v >= min && *v <= max)) fail(*n, fmt::format("{}: must be in [{}, {}]", key, min, max));
    out = *v;
  }
}

bool TomlSection::read_integer(const std::string& key, std::int64_t& out, std::int64_t min,
                               std::int64_t max) {
  const toml::node* n = get(key);
  if (!n) return false;
  auto v = n->value<std::int64_t>();
  if (!v || !n->is_integer()) fail(*n, key + ": expected an integer");
  if (*v < min || *v > max) fail(*n, fmt::format("{}: must be in [{}, {}]", key, min, max));
  out = *v;
  return true;
}

void TomlSection::boolean(const std::string& key, bool& out) {
  if (const toml::node* n = get(key)) {
    auto v = n->value<bool>();
    if (!v || !n->is_boolean()) fail(*n, key + ": expected true or false");
    out = *v;
  }
}

const toml::node* TomlSection::string(const std::string& key, std::string& out,
                                      const std::vector<std::string>& choices) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  auto v = n->value<std::string>();
  if (!v || !n->is_string()) fail(*n, key + ": expected a string");
  if (!choices.empty() && std::find(choices.begin(), choices.end(), *v) == choices.end())
    fail(*n, fmt::format("{}: '{}' is not one of {}", key, *v, fmt::join(choices, ", ")));
  out = *v;
  return n;
}

void TomlSection::strings(const std::string& key, std::vector<std::string>& out,
                          const std::vector<std::string>& choices) {
  const toml::node* n = get(key);
  if (!n) return;
  const toml::array* a = n->as_array();
  if (!a) fail(*n, key + ": expected an array of strings");
  out.clear();
  for (const toml::node& item : *a) {
    auto v = item.value<std::string>();
    if (!v) fail(item, key + ": expected an array of strings");
    if (!choices.empty() && std::find(choices.begin(), choices.end(), *v) == choices.end())
      fail(item, fmt::format("{}: '{}' is not one of {}", key, *v, fmt::join(choices, ", ")));
    out.push_back(*v);
  }
}

bool TomlSection::numbers(const std::string& key, std::vector<double>& out) {
  const toml::node* n = get(key);
  if (!n) return false;
  const toml::array* a = n->as_array();
  if (!a) fail(*n, key + ": expected an array of numbers");
  out.clear();
  for (const toml::node& item : *a) {
    auto v = item.value<double>();
    if (!v) fail(item, key + ": expected an array of numbers");
    out.push_back(*v);
  }
  return true;
}

void TomlSection::vector(const std::string& key, Eigen::VectorXd& out) {
  std::vector<double> v;
  if (numbers(key, v))
    out = Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void TomlSection::polynomial(const std::string& key, Polynomial& out) {
  std::vector<double> v;
  if (numbers(key, v)) {
    if (v.empty()) fail_key(key, "needs at least one coefficient");
    out = Polynomial(v);
  }
}

void TomlSection::transfer_function(const std::string& num_key, const std::string& den_key,
                                    TransferFunction& out) {
  Polynomial num = out.num(), den = out.den();
  polynomial(num_key, num);
  polynomial(den_key, den);
  try {
    out = TransferFunction(num, den);
  } catch (const ConfigError& e) {
    fail_key(den_key, e.what());
  }
}

void TomlSection::check_no_unknown_keys() const {
  if (!table_) return;
  for (const auto& [k, v] : *table_) {
    const std::string key(k.str());
    if (!used_.count(key)) fail(v, "unknown key '" + key + "'");
  }
}

}  // namespace ffrig
