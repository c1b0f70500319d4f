#include "ffrig/toml_origins.hpp"

#include "ffrig/toml_section.hpp"

namespace ffrig {
namespace {

// The two trees have the same shape (one is the other written and read back): walked together.
void walk(const toml::node& merged, const toml::node& written, const std::string& source,
          std::vector<TomlOrigin>& out) {
  const toml::source_region& at = written.source();
  const std::string from = toml_where(source, merged.source());
  if (at.begin.line != 0 && from != source)
    out.push_back({static_cast<std::int64_t>(at.begin.line),
                   static_cast<std::int64_t>(at.begin.column), from});
  if (const toml::table* m = merged.as_table()) {
    const toml::table* w = written.as_table();
    if (!w) return;
    for (const auto& [key, value] : *m)
      if (const toml::node* other = w->get(key.str())) walk(value, *other, source, out);
  } else if (const toml::array* m = merged.as_array()) {
    const toml::array* w = written.as_array();
    if (!w) return;
    for (std::size_t i = 0; i < m->size() && i < w->size(); ++i)
      walk(*m->get(i), *w->get(i), source, out);
  }
}

}  // namespace

std::vector<TomlOrigin> toml_origins(const toml::table& merged, const std::string& source,
                                     const std::string& text) {
  std::vector<TomlOrigin> out;
  const toml::table written = parse_toml_text(text, "written");
  for (const auto& [key, value] : merged)  // the root itself is no value of the user's
    if (const toml::node* other = written.get(key.str())) walk(value, *other, source, out);
  return out;
}

}  // namespace ffrig
