// ffrig-view: a read-only process on the rig's bus that serves a live page (it publishes
// nothing). It verifies every message as the other processes do (view_listener.hpp), keeps what
// the page shows (view_model.hpp), renders it 4 times a second (at once after a task's end, an
// update or a decision) into the snapshot slot, and serves the page with its live updates as
// server-sent events (view_server.hpp) on a thread of its own. The URL with its token is printed
// at start (stdout) and written to --ready-file.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <lcm/lcm-cpp.hpp>

#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/install_layout.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/mimo_rig.hpp"
#include "ffrig/rig/process_start.hpp"
#include "ffrig/rig/ready_file.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "session_files.hpp"
#include "snapshot_slot.hpp"
#include "view_listener.hpp"
#include "view_model.hpp"
#include "view_server.hpp"

namespace ffrig::view {
namespace {

/// "ADDR:PORT" (ADDR may be [v6]) into options. @throws ConfigError naming it.
void parse_listen(const std::string& listen, ServerOptions& o) {
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0)
    throw ConfigError(fmt::format("--listen {}: give ADDR:PORT, e.g. 0.0.0.0:8750", listen));
  std::string host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  int port = -1;
  try {
    port = std::stoi(listen.substr(colon + 1));
  } catch (const std::exception&) {
  }
  if (port < 0 || port > 65535)
    throw ConfigError(fmt::format("--listen {}: the port is not 0..65535", listen));
  o.host = host;
  o.port = port;
}

/// The page state is rendered this often, and at most this often when something came that the
/// page should show at once.
constexpr std::int64_t kRenderNs = 250'000'000, kUrgentNs = 50'000'000;

/// What one page shows: the config (a multi-axis config's axis: its one-axis view, mimo_rig.hpp),
/// the index of its axis (its bus at port + 4 a) and theta0 of its parameters (empty for a
/// custom plant: no theta0).
struct PageConfig {
  rig::LoadedConfig config;
  std::size_t axis = 0;
  std::vector<double> theta0;
};

/// The page of axis `axis` of a multi-axis config (its row of theta0 from the [[feedforward]]
/// entries that feed its drive), else of the one-axis config itself. @throws ConfigError for a
/// multi-axis config without --axis (the axes named) and for --axis on a one-axis config.
PageConfig page_config(const rig::ProcessOptions& options, const std::string& axis) {
  PageConfig page;
  if (rig::is_multi_axis_config(options.config_path, options.config_overrides)) {
    rig::MimoRig stage = rig::load_mimo_rig(options.config_path, options.config_overrides);
    if (axis.empty())
      throw ConfigError(fmt::format(
          "{}: a {}-axis stage: --axis names the axis this page shows (one ffrig-view per axis)",
          options.config_path, stage.size()));
    page.axis = stage.axis_index(axis);
    const rig::LoadedConfig whole = rig::load_config(options.config_path, options.config_overrides);
    const MimoConfig& m = *whole.rig.mimo;
    if (!m.custom_plant) {
      const Eigen::VectorXd theta0 = mimo_theta0(m);
      for (const Eigen::Index i : axis_parameters(stage.model.cff, page.axis))
        page.theta0.push_back(theta0[i]);
    }
    page.config = std::move(stage.axes[page.axis]);
    return page;
  }
  if (!axis.empty())
    throw ConfigError(
        fmt::format("--axis {}: {} has no [[axes]] (a one-axis stage)", axis, options.config_path));
  page.config = rig::load_config(options.config_path, options.config_overrides);
  const RigConfig& c = page.config.rig;
  if (c.plant_form != PlantForm::kCustom)  // a custom plant has no theta0
    page.theta0.assign(c.theta0.data(), c.theta0.data() + c.theta0.size());
  return page;
}

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-view: a live page of the rig (theta per task with its 95% interval, the servo error "
      "of the running task, rms(e) per task, heartbeats, refusals and warnings), served over "
      "HTTP from a read-only listener on the bus. Prints the URL with its token at start."};
  rig::ProcessOptions options;
  std::string listen = "127.0.0.1:8750", unix_path, ready_file;
  std::string web_dir, session_dir;
  rig::add_process_options(app, options, "rig configuration (TOML): [lcm], theta0");
  app.add_option("--listen", listen,
                 "ADDR:PORT to serve on (default 127.0.0.1:8750; 0.0.0.0:PORT for a lab network; "
                 "port 0: any free one); every request needs the printed token");
  app.add_option("--unix", unix_path,
                 "serve on this Unix socket instead (scripts/rig relays it to the host's "
                 "loopback from the rig's network namespace)");
  app.add_option("--web-dir", web_dir, "the page's files (default: the data folder's view/)");
  app.add_option("--ready-file", ready_file,
                 "write this file (JSON: process, pid, bus, url, token) once serving");
  app.add_option("--session", session_dir,
                 "serve this finished session from its folder (session.lcmlog, the last two task "
                 "files) instead of listening to the bus; with its rig.toml as --config");
  std::string axis;
  app.add_option("--axis", axis,
                 "a multi-axis config ([[axes]]): the axis this page shows, by name: its bus "
                 "(port + 4 a), its row of theta, its folder SESSION/NAME with --session");
  CLI11_PARSE(app, argc, argv);

  ServerOptions server_options;
  parse_listen(listen, server_options);
  server_options.unix_path = unix_path;
  server_options.web_dir = web_dir.empty() ? data_dir() + "/view" : web_dir;

  const PageConfig page = page_config(options, axis);
  const rig::LoadedConfig& config = page.config;
  // A finished session is read from its files: no bus (a memq:// instance to subscribe on).
  const std::string bus =
      session_dir.empty()
          ? rig::axis_bus_url(rig::bus_url(config.process.lcm, options.url), page.axis)
          : "memq://";
  rig::install_shutdown_handlers();
  auto lcm = rig::open_bus(bus);
  const rig::AuthSettings auth = rig::auth_settings(config.process.lcm, options.auth, config.path);
  rig::RigBus rig_bus(*lcm, bus, config.process.lcm.bounds, "ffrig-view");
  ViewModel model(page.theta0, config.process.lcm.heartbeat_period);
  ViewListener listener(*lcm, &rig_bus.of(rig::channel::kServoBlock), model, auth,
                        config.process.lcm.bounds, config.process.lcm.queue_capacity);

  SnapshotSlot slot;
  std::int64_t session_end_ns = -1;  // the page's "now" for a finished session
  if (!session_dir.empty()) session_end_ns = play_session(session_dir, listener, model, auth);
  slot.publish(model.render(session_end_ns >= 0 ? session_end_ns : rig::monotonic_ns()));
  ViewServer server(slot, server_options);
  server.start();
  fmt::print("ffrig-view: {}\n", server.url());
  if (unix_path.empty() && server_options.host != "127.0.0.1" && server_options.host != "::1" &&
      server_options.host != "localhost")
    fmt::print(
        "ffrig-view: listening beyond this host on {}: anyone with the URL (its token) "
        "sees the page\n",
        server_options.host);
  std::fflush(stdout);
  fmt::print(stderr, "ffrig-view: listening on {}\n", bus);
  std::fflush(stderr);
  rig::announce_ready(ready_file, "ffrig-view", bus,
                      {{"url", server.url()},
                       {"token", server.token()},
                       {"port", std::to_string(server.port())},
                       {"unix", unix_path}});

  if (session_end_ns >= 0) {  // a finished session: the page stays as it is
    while (!rig::shutdown_requested()) ::usleep(100'000);
    server.stop();
    return 0;
  }
  std::int64_t rendered_ns = rig::monotonic_ns();
  while (!rig::shutdown_requested()) {
    if (rig_bus.handle_within(20'000'000) < 0) {
      fmt::print(stderr, "ffrig-view: the bus failed ({})\n", bus);
      break;
    }
    const std::int64_t now = rig::monotonic_ns();
    if (now - rendered_ns >= (model.urgent() ? kUrgentNs : kRenderNs)) {
      slot.publish(model.render(now));
      rendered_ns = now;
    }
  }
  server.stop();
  return 0;
}

}  // namespace
}  // namespace ffrig::view

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-view", ffrig::view::run, argc, argv);
}
