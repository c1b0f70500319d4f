// ffrig-controller: runs a tuning session over the bus. Thin program over ControllerNode.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <optional>

#include "controller_node.hpp"
#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/mimo_rig.hpp"
#include "ffrig/rig/process_start.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {
namespace {

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-controller: runs task after task on the bus: reference r, feedback Cfb and "
      "feedforward Cff(theta); publishes u(k) on FFRIG_PLANT_U, closes each sample with y(k) "
      "from FFRIG_PLANT_Y, and applies a new theta from FFRIG_THETA only between tasks and only "
      "if it passes the checks ([limits] of the config)."};
  ProcessOptions options;
  std::string clock, method, summary, axis;
  std::int64_t tasks = 0;
  add_process_options(app, options);
  app.add_option("--clock", clock, "lockstep or realtime (default: [controller] clock)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--method", method,
                 "instrument the session tunes with (default: [tuning] method)");
  app.add_option("--tasks", tasks, "tasks in the session (default: [rig] tasks)")
      ->check(CLI::PositiveNumber);
  app.add_option("--summary", summary, "write a JSON summary of the session to this file");
  app.add_option("--axis", axis,
                 "a multi-axis config ([[axes]]): the axis this controller runs, by name (its "
                 "bus is the axis's own, docs/_incoming/mimorig.md)");
  CLI11_PARSE(app, argc, argv);

  // A multi-axis config: this axis's one-axis view, its row of the loop and its bus.
  std::optional<MimoRig> rig;
  std::optional<MimoAxisSetup> setup;
  std::size_t axis_index = 0;
  if (is_multi_axis_config(options.config_path, options.config_overrides)) {
    rig = load_mimo_rig(options.config_path, options.config_overrides);
    if (axis.empty())
      throw ConfigError(
          fmt::format("{}: a {}-axis stage: --axis names the axis this controller "
                      "runs",
                      options.config_path, rig->size()));
    axis_index = rig->axis_index(axis);
    setup = rig->axis_setup(axis_index);
  } else if (!axis.empty()) {
    throw ConfigError(
        fmt::format("--axis {}: {} has no [[axes]] (a one-axis stage)", axis, options.config_path));
  }
  LoadedConfig config =
      rig ? rig->axes[axis_index] : load_config(options.config_path, options.config_overrides);
  if (!clock.empty())
    config.process.controller.clock =
        clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  if (!method.empty()) config.rig.estimator.method = parse_method(method);
  if (tasks > 0) config.rig.tasks = tasks;
  if (!summary.empty()) config.process.controller.summary = summary;
  const std::string base_url = bus_url(config.process.lcm, options.url);
  config.process.lcm.url = axis_bus_url(base_url, axis_index);
  if (setup) setup->stage_bus_url = base_url;  // axis 0's bus: FFRIG_STAGE_Y
  const auto& cs = config.process.controller;
  // u, y, servo samples on their ports (bus.hpp).
  ProcessBus process(config, config.process.lcm.url, options.auth, "controller",
                     {0, {cs.realtime_priority, cs.lock_memory, cs.cpu}});
  ControllerNode node(config, process.bus, process.heartbeat, process.auth,
                      setup ? &*setup : nullptr);
  process.heartbeat.start();
  return node.run();
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-controller", ffrig::rig::run, argc, argv);
}
