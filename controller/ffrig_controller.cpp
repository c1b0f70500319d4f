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
  std::string config_path = default_config_path();
  std::string url, clock, method, summary;
  std::int64_t tasks = 0;
  std::vector<std::string> config_overrides;
  add_override_option(app, config_overrides);
  app.add_option("--config", config_path, "rig configuration (TOML)");
  app.add_option("--lcm-url", url, "LCM provider URL (default: [lcm] url, host-only ttl=0)");
  app.add_option("--clock", clock, "lockstep or realtime (default: [controller] clock)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--method", method,
                 "instrument the session tunes with (default: [tuning] method)");
  app.add_option("--tasks", tasks, "tasks in the session (default: [rig] tasks)")
      ->check(CLI::PositiveNumber);
  app.add_option("--summary", summary, "write a JSON summary of the session to this file");
  AuthOptions auth_options;
  add_auth_options(app, auth_options);
  CLI11_PARSE(app, argc, argv);

  LoadedConfig config = load_config(config_path, config_overrides);
  if (!clock.empty())
    config.process.controller.clock =
        clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
  if (!method.empty()) config.rig.estimator.method = parse_method(method);
  if (tasks > 0) config.rig.tasks = tasks;
  if (!summary.empty()) config.process.controller.summary = summary;
  config.process.lcm.url = bus_url(config.process.lcm, url);
  install_shutdown_handlers();
  const auto& cs = config.process.controller;
  // Realtime only: a lockstep loop runs as fast as the bus allows and, at SCHED_FIFO, would
  // starve the logger. Before the bus opens, so that LCM's receive thread inherits the policy.
  if (cs.clock == ClockMode::kRealtime)
    enter_realtime({cs.realtime_priority, cs.lock_memory, cs.cpu}, "ffrig-controller");
  auto lcm = open_bus(config.process.lcm.url);
  const AuthSettings auth = auth_settings(config.process.lcm, auth_options, config.path);
  Heartbeat heartbeat(config.process.lcm.url, "controller", config.process.lcm.heartbeat_period,
                      auth);
  // u, y, servo samples on their ports (bus.hpp); every socket it receives on bounded
  RigBus rig_bus(*lcm, config.process.lcm.url, config.process.lcm.bounds, "ffrig-controller");
  ControllerNode node(config, rig_bus, heartbeat, auth);
  heartbeat.start();
  return node.run();
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-controller", ffrig::rig::run, argc, argv);
}
