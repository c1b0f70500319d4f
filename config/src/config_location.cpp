#include "ffrig/config_location.hpp"

#include "ffrig/toml_section.hpp"

namespace ffrig {

std::string where_in_config(const toml::table& root, const std::string& source,
                            const std::vector<ConfigKey>& keys) {
  for (const auto& [section, key] : keys) {
    const toml::table* s = root[section].as_table();
    if (!s) continue;
    if (key.empty()) {
      // An implicit table (only dotted keys or sub-tables) has no line of its own.
      if (s->source().begin.line != 0) return toml_where(source, s->source());
      continue;
    }
    if (const toml::node* n = s->get(key)) return toml_where(source, n->source());
  }
  return source;
}

}  // namespace ffrig
