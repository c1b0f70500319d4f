// ffrig-tuner: the program; the node is tuner_node.hpp. Options, bus, heartbeat, node.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/confined_file.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/priority.hpp"
#include "ffrig/rig/process_start.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/session.hpp"

#include "mimo_offline.hpp"
#include "mimo_tuner_node.hpp"
#include "tuner_node.hpp"

#include "ffrig/errors.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/mimo_rig.hpp"

namespace ffrig::rig {
namespace {

// --watch (or --live) on a multi-axis config: every axis's task files (or servo samples), one
// update of every theta, sent on every axis's bus.
int run_multi_axis(const ProcessOptions& options, const std::string& method, const std::string& dir,
                   bool live) {
  MimoRig rig = load_mimo_rig(options.config_path, options.config_overrides);
  if (!method.empty()) rig.estimator.method = parse_method(method);
  const auto& tc = rig.process.tuner;
  const std::string base = bus_url(rig.process.lcm, options.url);
  const std::string session = dir.empty() ? rig.process.logger.dir : dir;
  std::vector<std::unique_ptr<ProcessBus>> processes;
  std::vector<TunerAxisBus> buses;
  for (std::size_t a = 0; a < rig.size(); ++a) {
    processes.push_back(
        std::make_unique<ProcessBus>(rig.axes[a], axis_bus_url(base, a), options.auth, "tuner",
                                     ProcessPriority{tc.nice, {tc.realtime_priority, false, -1}}));
    // Each axis's logger writes into the subfolder of its name (ffrig-logger --axis).
    buses.push_back({&processes.back()->bus, &processes.back()->heartbeat, &rig.axes[a].rig,
                     confinement_folder(session + "/" + rig.name(a))});
  }
  MimoTunerNode node(rig.axes[0], rig.model, rig.estimator, buses, processes[0]->auth, live);
  for (auto& p : processes) {
    p->heartbeat.set_state(live ? state::kListening : state::kWatching);
    p->heartbeat.start();
  }
  fmt::print(stderr, "ffrig-tuner: {} of {} axes from {} on, method {}\n",
             live ? "live on the servo samples" : "watching the task files", rig.size(), base,
             method_name(rig.estimator.method));
  return node.run();
}

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-tuner: estimates theta^{j+1} from task data with the instrument of [tuning] method "
      "(or --method). Exactly one of --log, --watch, --live."};
  ProcessOptions options;
  std::string method, dir;
  std::vector<std::string> logs;
  bool watch = false, live = false, once = false;
  std::string json_out_path;
  add_process_options(app, options);
  app.add_option("--method", method,
                 "instrument: " + method_names() + " (default: [tuning] method)");
  app.add_option("--log", logs,
                 "a logged task file; prints the update as JSON (m2: two files). A multi-axis "
                 "config: any one axis's file SESSION/<axis>/task_NNNN.lcmlog of a task (every "
                 "axis's file of it is read)");
  app.add_flag("--watch", watch,
               "estimate from each task file the logger announces; broadcast theta");
  app.add_flag("--live", live, "assemble tasks from the servo samples on the bus; broadcast theta");
  app.add_option("--dir", dir,
                 "--watch: the session folder; only task files inside it are read (default: "
                 "[logger] dir up to its first strftime pattern)");
  app.add_option("--json-out", json_out_path,
                 "also write each update here, one JSON object per line (as printed)");
  app.add_flag("--once", once, "--watch/--live: exit after the first update (0) or refusal (1)");
  CLI11_PARSE(app, argc, argv);
  if ((logs.empty() ? 0 : 1) + (watch ? 1 : 0) + (live ? 1 : 0) != 1) {
    fmt::print(stderr,
               "ffrig-tuner: give exactly one of --log FILE, --watch, --live (see --help)\n");
    return 2;
  }

  // --json-out: every update also as one JSON line in this file, for scripts (they read the
  // file, not this process's output).
  std::ofstream json_out;
  if (!json_out_path.empty()) {
    json_out.open(json_out_path, std::ios::app);
    if (!json_out) throw IoError("--json-out " + json_out_path + ": cannot write there");
  }
  if (is_multi_axis_config(options.config_path, options.config_overrides)) {
    if (!logs.empty()) {
      MimoRig rig = load_mimo_rig(options.config_path, options.config_overrides);
      if (!method.empty()) rig.estimator.method = parse_method(method);
      return mimo_offline(rig, logs, options.auth, json_out.is_open() ? &json_out : nullptr);
    }
    return run_multi_axis(options, method, dir, live);
  }
  LoadedConfig config = load_config(options.config_path, options.config_overrides);
  if (!method.empty()) config.rig.estimator.method = parse_method(method);
  const std::string bus = bus_url(config.process.lcm, options.url);
  if (!logs.empty()) {
    // Offline: no bus needed; an in-memory provider stands in. The files' events are verified
    // with the key (of any one session unless the config or --session-id names it).
    const AuthSettings auth = auth_settings(config.process.lcm, options.auth, config.path, logs);
    auto lcm = std::make_unique<lcm::LCM>("memq://");
    Heartbeat heartbeat("memq://", "tuner", 60.0, auth);
    TunerNode node(config, *lcm, heartbeat, false, true, auth);
    if (json_out.is_open()) node.also_write_updates_to(&json_out);
    return node.offline(logs);
  }
  // Realtime clock: SCHED_FIFO below the loop (README, "The realtime clock"). --live: the servo
  // samples on their own port (bus.hpp).
  ProcessBus process(
      config, bus, options.auth, "tuner",
      {config.process.tuner.nice, {config.process.tuner.realtime_priority, false, -1}});
  Heartbeat& heartbeat = process.heartbeat;
  const std::string folder = confinement_folder(dir.empty() ? config.process.logger.dir : dir);
  TunerNode node(config, process.bus, heartbeat, live, once, process.auth, folder);
  if (json_out.is_open()) node.also_write_updates_to(&json_out);
  node.warm_up();
  heartbeat.set_state(live ? state::kListening : state::kWatching);
  heartbeat.start();
  fmt::print(stderr, "ffrig-tuner: {} on {}, method {}\n", live ? "live" : "watching task files",
             bus, method_name(config.rig.estimator.method));
  return node.run();
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-tuner", ffrig::rig::run, argc, argv);
}
