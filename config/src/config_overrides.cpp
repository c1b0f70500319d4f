#include "ffrig/config_overrides.hpp"

#include <fmt/format.h>

#include <sstream>

#include "ffrig/errors.hpp"
#include "ffrig/toml_depth.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig {
namespace {

bool is_bare_key(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? dot : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

void apply_one(toml::table& root, const std::string& text) {
  const std::string name = kOverrideSource + text;
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) throw ConfigError(name + ": expected section.key=value");
  std::string path = text.substr(0, eq), value = text.substr(eq + 1);
  while (!path.empty() && path.back() == ' ') path.pop_back();
  std::vector<std::string> parts = split_path(path);
  if (parts.size() < 2)
    throw ConfigError(name + ": expected section.key=value (the key in its [section])");
  for (const std::string& p : parts)
    if (!is_bare_key(p))
      throw ConfigError(fmt::format("{}: '{}' is not a key (letters, digits, '_', '-')", name, p));
  if (value.find_first_of("\r\n") != std::string::npos)
    throw ConfigError(name + ": the value must be on one line");
  const std::string key = parts.back();
  parts.pop_back();
  std::string section;
  for (const std::string& p : parts) section += (section.empty() ? "" : ".") + p;

  // Parsed as the document "[section]\nkey = value", named after the override: its nodes keep
  // that name as their source when moved into `root`.
  toml::table doc;
  const std::string doc_text = fmt::format("[{}]\n{} = {}\n", section, key, value);
  // A deep dotted key or value crashes toml++ as it would in a file (toml_depth.hpp).
  if (!toml_depth_problem(doc_text, name).empty())
    throw ConfigError(
        fmt::format("{}{}: nested deeper than {} levels (dotted key segments, "
                    "arrays and inline tables); a config needs a few",
                    name.substr(0, 80), name.size() > 80 ? "..." : "", kMaxTomlDepth));
  try {
    doc = toml::parse(doc_text, name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(
        fmt::format("{}: the value is not TOML ({}); strings need quotes, e.g. "
                    "{}=\"{}\"",
                    name, e.description(), path, value));
  }
  toml::table* src = &doc;
  toml::table* dst = &root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    toml::table* next_src = (*src)[parts[i]].as_table();
    if (!next_src || next_src->size() != 1 || src->size() != 1)
      throw ConfigError(name + ": the value must be one TOML value");
    toml::node* existing = dst->get(parts[i]);
    if (!existing) {  // a section the file does not have: the override brings it whole
      dst->insert(parts[i], std::move(*next_src));
      return;
    }
    dst = existing->as_table();
    if (!dst) throw ConfigError(fmt::format("{}: [{}] is not a table in the file", name, parts[i]));
    src = next_src;
  }
  toml::node* v = src->get(key);
  if (!v || src->size() != 1) throw ConfigError(name + ": the value must be one TOML value");
  dst->insert_or_assign(key, std::move(*v));
}

}  // namespace

void apply_overrides(toml::table& root, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) apply_one(root, o);
}

toml::table load_toml_with_overrides(const std::string& path,
                                     const std::vector<std::string>& overrides) {
  toml::table root = parse_toml_file(path);
  apply_overrides(root, overrides);
  return root;
}

std::string to_toml_text(const toml::table& root) {
  std::ostringstream out;
  out << toml::toml_formatter(root) << "\n";
  return out.str();
}

}  // namespace ffrig
