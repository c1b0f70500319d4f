// ffrig-alarm-calibration: how often each alarm fires on one stage (alarm_calibration.hpp), as a
// Markdown table on stdout. scripts/calibrate_alarms.sh runs it on the stages of the calibration
// table (docs/generated/alarm_calibration.md).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/study/alarm_calibration.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "Rejection rates of ffrig's alarms (model-set tests, instrument disagreement, the "
      "stop rule) over Monte Carlo realizations of one stage"};
  std::string config, title;
  std::vector<std::string> overrides;
  std::size_t realizations = 400;
  int tasks = 4;
  app.add_option("--config", config, "the stage's rig config (TOML)")->required();
  app.add_option("--set", overrides, "a config override, section.key=value (repeatable)");
  app.add_option("--title", title, "the table's heading (default: the config path)");
  app.add_option("--realizations", realizations, "Monte Carlo realizations m")
      ->capture_default_str();
  app.add_option("--tasks", tasks, "tasks (updates) per realization, >= 2")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const ffrig::RigConfig rig = ffrig::load_rig_config(config, overrides);
    const auto c = ffrig::study::calibrate_alarms(rig, realizations, tasks);
    fmt::print("{}", ffrig::study::alarm_table(title.empty() ? config : title, c));
  } catch (const ffrig::Error& e) {
    fmt::print(stderr, "ffrig-alarm-calibration: {}\n", e.what());
    return 1;
  }
  return 0;
}
