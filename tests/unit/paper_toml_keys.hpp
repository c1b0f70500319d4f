// The keys config/paper.toml shows per section (config_keys_test.cpp, process_keys_test.cpp:
// the shipped file shows every key of the key tables).
#pragma once

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace ffrig {

// The keys config/paper.toml shows per section, commented-out ones ("# sign = ...") too.
inline std::map<std::string, std::set<std::string>> paper_toml_keys() {
  std::ifstream f(std::string(FFRIG_SOURCE_DIR) + "/config/paper.toml");
  std::map<std::string, std::set<std::string>> keys;
  std::string line, section;
  // A key line, or a commented one ("# sign = ..."; not prose like "# Cfb = num / den").
  const std::regex header(R"(^\[(\w+)\])"), key(R"(^(\w+) = |^# ([a-z_]+) = )");
  std::smatch m;
  while (std::getline(f, line)) {
    if (std::regex_search(line, m, header))
      section = m[1];
    else if (std::regex_search(line, m, key) && !section.empty())
      keys[section].insert(m[1].matched ? m[1].str() : m[2].str());
  }
  return keys;
}

}  // namespace ffrig
