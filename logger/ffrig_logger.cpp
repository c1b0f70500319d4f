// ffrig-logger: the program; the node is logger_node.hpp. Options, bus, heartbeat, node.
#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/mimo_rig.hpp"
#include "ffrig/rig/priority.hpp"
#include "ffrig/rig/process_start.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/repair.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "ffrig/rig/task_log.hpp"

#include "logger_node.hpp"

namespace ffrig::rig {
namespace {

std::string expand_time(const std::string& pattern) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[512];
  const std::size_t n = std::strftime(buf, sizeof buf, pattern.c_str(), &tm);
  return n > 0 ? std::string(buf, n) : pattern;
}

std::int64_t seconds_ns(double s) { return static_cast<std::int64_t>(s * 1e9); }

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-logger: records the rig's channels into LCM log files, one per task "
      "(task_NNNN.lcmlog, playable with lcm-logplayer) plus session.lcmlog and index.json, and "
      "announces each finished task file on FFRIG_TASK_FILE. Started on a folder that holds a "
      "session's index.json, it resumes that session."};
  ProcessOptions options;
  std::string dir;
  add_process_options(app, options);
  app.add_option("--dir", dir, "session folder (default: [logger] dir)");
  std::string axis;
  app.add_option("--axis", axis,
                 "a multi-axis config ([[axes]]): the axis this logger records, by name, from "
                 "its bus into the subfolder of its name (docs/_incoming/mimorig.md)");
  CLI11_PARSE(app, argc, argv);

  std::size_t axis_index = 0;
  std::string axis_folder;
  LoadedConfig config;
  if (is_multi_axis_config(options.config_path, options.config_overrides)) {
    const MimoRig rig = load_mimo_rig(options.config_path, options.config_overrides);
    if (axis.empty())
      throw ConfigError(fmt::format(
          "{}: a {}-axis stage: --axis names the axis this logger records (one logger per axis)",
          options.config_path, rig.size()));
    axis_index = rig.axis_index(axis);
    config = rig.axes[axis_index];
    axis_folder = "/" + axis;
  } else if (!axis.empty()) {
    throw ConfigError(
        fmt::format("--axis {}: {} has no [[axes]] (a one-axis stage)", axis, options.config_path));
  } else {
    config = load_config(options.config_path, options.config_overrides);
  }
  const std::string bus = axis_bus_url(bus_url(config.process.lcm, options.url), axis_index);
  // Realtime clock: SCHED_FIFO below the loop (README, "The realtime clock"). The servo samples
  // come on their own port (bus.hpp).
  ProcessBus process(
      config, bus, options.auth, "logger",
      {config.process.logger.nice, {config.process.logger.realtime_priority, false, -1}});
  RigBus& rig_bus = process.bus;
  Heartbeat& heartbeat = process.heartbeat;
  LoggerNode node(config, expand_time(dir.empty() ? config.process.logger.dir : dir) + axis_folder,
                  rig_bus, heartbeat, process.auth);
  heartbeat.set_state(state::kIdle);
  heartbeat.start();
  fmt::print("ffrig-logger: logging the rig's {} channels from {} into {}\n", kChannels.size(), bus,
             node.dir());
  std::fflush(stdout);
  const std::int64_t tick_ns =
      std::min<std::int64_t>(seconds_ns(config.process.logger.repair_interval) / 2, 20'000'000);
  while (!shutdown_requested()) {
    if (rig_bus.handle_within(tick_ns) < 0) {
      fmt::print(stderr, "ffrig-logger: LCM handle failed on {}\n", bus);
      break;  // close the files all the same
    }
    node.tick();
  }
  rig_bus.handle_ready();
  node.close("the logger was shut down during the task");
  heartbeat.set_state(state::kStopped);
  fmt::print("ffrig-logger: shut down, files closed\n");
  return 0;
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-logger", ffrig::rig::run, argc, argv);
}
