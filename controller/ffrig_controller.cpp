// ffrig-controller: runs a tuning session over the bus. Thin program over ControllerNode.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "controller_node.hpp"
#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/guarded_main.hpp"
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
  std::string clock, method, summary;
  std::int64_t tasks = 0;
  add_process_options(app, options);
  app.add_option("--clock", clock, "lockstep or realtime (default: [controller] clock)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--method", method,
                 "instrument the session tunes with (default: [tuning] method)");
  app.add_option("--tasks", tasks, "tasks in the session (default: [rig] tasks)")
      ->check(CLI::PositiveNumber);
  app.add_option("--summary", summary, "write a JSON summary of the session to this file");
  CLI11_PARSE(app, argc, argv);

  LoadedConfig config = load_config(options.config_path, options.config_overrides);
  if (!clock.empty())
    config.process.controller.clock =
        clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  if (!method.empty()) config.rig.estimator.method = parse_method(method);
  if (tasks > 0) config.rig.tasks = tasks;
  if (!summary.empty()) config.process.controller.summary = summary;
  config.process.lcm.url = bus_url(config.process.lcm, options.url);
  const auto& cs = config.process.controller;
  // u, y, servo samples on their ports (bus.hpp).
  ProcessBus process(config, config.process.lcm.url, options.auth, "controller",
                     {0, {cs.realtime_priority, cs.lock_memory, cs.cpu}});
  ControllerNode node(config, process.bus, process.heartbeat, process.auth);
  process.heartbeat.start();
  return node.run();
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-controller", ffrig::rig::run, argc, argv);
}
