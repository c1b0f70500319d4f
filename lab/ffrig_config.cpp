// ffrig-config: the rig's config as the processes will read it. Loads --config with its --set
// overrides exactly as every process does (so a bad file or override is refused here first, by
// name) and prints it: --toml the merged file (what scripts/rig writes as a session's rig.toml:
// the processes then read one file), --json the values in effect, defaults included, for
// scripts that must not repeat the defaults (with "feedback": the loop's margins, max|S| and
// max|T|, feedback_report.hpp), --feedback those checks as lines for the console, --keys the
// reference of the keys (config_keys.hpp).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/config_keys.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/lab/feedback_report.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/process_keys.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/toml_origins.hpp"

namespace ffrig::rig {
namespace {

// The values in effect: every key from the key tables (config_keys.hpp, process_keys.hpp), the
// basis's names and units, the instruments, and the loop's checks.
nlohmann::json effective(const LoadedConfig& c) {
  std::vector<std::string> methods;
  for (Method m : all_methods()) methods.push_back(method_name(m));
  nlohmann::json j = rig_config_values(c.rig);
  j["config"] = c.path;
  j["basis"]["names"] = c.rig.basis.names();
  j["basis"]["units"] = c.rig.basis.units();
  j.update(process_values(c.process));  // [lcm], [controller], ...: process_keys.hpp's table
  j["methods"] = methods;
  // [feedback]'s num and den beside the checks of the loop they make (margins, max|S|, ...).
  j["feedback"].update(lab::feedback_checks_json(lab::config_feedback_checks(c.rig)));
  return j;
}

void write_origins(const std::string& path, const toml::table& merged, const std::string& source,
                   const std::string& text) {
  nlohmann::json out = nlohmann::json::array();
  for (const TomlOrigin& o : toml_origins(merged, source, text))
    out.push_back({{"line", o.line}, {"column", o.column}, {"from", o.from}});
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw ConfigError("--origins " + path + ": cannot write it");
  fmt::print(f, "{}\n", out.dump());
  if (std::fclose(f) != 0) throw ConfigError("--origins " + path + ": cannot write it");
}

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-config: checks a rig config (with --set overrides) as the processes read it and "
      "prints it: --toml the merged file, --json the values in effect (defaults included)."};
  std::string config_path = default_config_path();
  std::vector<std::string> config_overrides;
  bool toml = false, json = false, feedback = false, keys = false;
  app.add_option("--config", config_path, "rig configuration (TOML)");
  add_override_option(app, config_overrides);
  app.add_flag("--toml", toml, "print the file with the overrides applied, as TOML");
  app.add_flag("--json", json, "print the values in effect as JSON");
  std::string origins_path;
  app.add_option("--origins", origins_path,
                 "with --toml: write here, as JSON, where each value of the printed file came "
                 "from (the --config file's line:column, or the --set): scripts/rig maps a "
                 "process's error in a session's rig.toml back to the user's file with it");
  app.add_flag("--feedback", feedback,
               "print the feedback checks of L = P Cfb (margins, max|S|, max|T|, warnings)");
  app.add_flag("--keys", keys,
               "print the reference of every section's keys (type, default, unit, meaning) "
               "as Markdown (docs/generated/config_keys.md)");
  CLI11_PARSE(app, argc, argv);
  if (int{toml} + int{json} + int{feedback} + int{keys} != 1) {
    fmt::print(stderr, "ffrig-config: give one of --toml, --json, --feedback, --keys\n");
    return 2;
  }
  if (keys) {
    fmt::print("{}{}", rig_config_reference(), process_reference());
    return 0;
  }
  const LoadedConfig config = load_config(config_path, config_overrides);  // validates
  if (feedback) {
    for (const std::string& line : describe(lab::config_feedback_checks(config.rig)))
      fmt::print("{}\n", line);
  } else if (toml) {
    const toml::table merged = load_toml_with_overrides(config_path, config_overrides);
    const std::string text = to_toml_text(merged);
    if (!origins_path.empty()) write_origins(origins_path, merged, config_path, text);
    fmt::print("{}", text);
  } else {
    fmt::print("{}\n", effective(config).dump(1));
  }
  return 0;
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-config", ffrig::rig::run, argc, argv);
}
