// ffrig-status: a listener on the rig's bus (it publishes nothing).
//   (default)  listens --wait seconds, then prints who is alive with their heartbeats (state,
//              task, messages received per second, losses, decode errors, last error), the rate
//              of every FFRIG_ channel and the last task end and theta decision seen
//   --channels prints the rig's channel table (rig/channels.hpp) and exits
//   --follow   prints one line per task of a running session (theta, rms and max |e|, the
//              update's theta_next with its 95 % interval, what the controller did with it) and
//              exits when the controller's heartbeat says the session is over
// --json prints the same as JSON (one object, or one object per task line with --follow).
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <string>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/process_start.hpp"
#include "ffrig/rig/ready_file.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "status_listener.hpp"

namespace ffrig::rig {
namespace {

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-status: listens to the rig's bus (publishes nothing). Prints who is alive with their "
      "heartbeats, channel rates and the last task; --follow prints one line per task of a "
      "running session and exits when the session is over."};
  ProcessOptions options;
  double wait_s = 1.6, idle_s = 0.0;
  bool follow = false, as_json = false;
  std::string ready_file;
  add_process_options(app, options, "rig configuration (TOML), for [lcm]");
  app.add_option("--wait", wait_s, "[s] how long to listen (status)")->check(CLI::PositiveNumber);
  app.add_flag("--follow", follow, "print one line per task until the session is over");
  app.add_option("--idle-timeout", idle_s,
                 "[s] --follow: give up when no message came this long (0: never)");
  app.add_flag("--json", as_json, "print JSON");
  app.add_option("--ready-file", ready_file,
                 "write this file (JSON: process, pid, bus) once listening (ready_file.hpp)");
  bool list_channels = false;
  app.add_flag("--channels", list_channels,
               "print the rig's channel table (channel, type, publisher, subscribers, rate, "
               "meaning; Markdown, or JSON with --json) and exit");
  std::vector<std::string> finished;
  app.add_option("--finished", finished,
                 "PROCESS=WHAT: this process ran to its end and exited (scripts/rig status: the "
                 "controller after its session); shown as finished, not missing (repeatable)");
  CLI11_PARSE(app, argc, argv);
  if (list_channels) {
    fmt::print("{}", as_json ? channels_json().dump(1) + "\n" : channels_markdown());
    return 0;
  }

  const LoadedConfig config = load_config(options.config_path, options.config_overrides);
  const std::string bus = bus_url(config.process.lcm, options.url);
  install_shutdown_handlers();
  auto lcm = open_bus(bus);
  const AuthSettings auth = auth_settings(config.process.lcm, options.auth, config.path);
  // --follow: the servo samples from their own port (bus.hpp); every socket it receives on bounded
  RigBus rig_bus(*lcm, bus, config.process.lcm.bounds, "ffrig-status");
  StatusListener listener(*lcm, config.rig, follow, as_json, config.process.lcm.queue_capacity,
                          auth, follow ? &rig_bus.of(channel::kServoBlock) : nullptr,
                          config.process.lcm.bounds);
  for (const std::string& f : finished) {
    const std::size_t eq = f.find('=');
    listener.mark_finished(f.substr(0, eq), eq == std::string::npos ? "" : f.substr(eq + 1));
  }
  fmt::print(stderr, "ffrig-status: listening on {}\n", bus);
  std::fflush(stderr);
  announce_ready(ready_file, "ffrig-status", bus);

  const std::int64_t t0 = monotonic_ns();
  if (!follow) {
    while (!shutdown_requested() && monotonic_ns() - t0 < static_cast<std::int64_t>(wait_s * 1e9))
      rig_bus.handle_within(20'000'000);
    listener.print_status(static_cast<double>(monotonic_ns() - t0) * 1e-9, bus);
    return listener.missing_processes() == 0 ? 0 : 1;
  }
  std::int64_t last_message_ns = monotonic_ns();
  while (!shutdown_requested()) {
    if (rig_bus.handle_within(20'000'000) > 0) last_message_ns = monotonic_ns();
    // The last decision may arrive just after the controller's final heartbeat.
    if (listener.session_over() && monotonic_ns() - listener.session_over_ns() > 300'000'000) break;
    if (idle_s > 0 && monotonic_ns() - last_message_ns > static_cast<std::int64_t>(idle_s * 1e9)) {
      fmt::print(stderr, "ffrig-status: no message for {} s\n", idle_s);
      listener.flush(true);
      return 1;
    }
  }
  listener.flush(true);
  return listener.session_ran() ? 0 : 1;
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-status", ffrig::rig::run, argc, argv);
}
