// What each of the rig's four processes does before its node exists, in one place: the options
// they share (--config, --set, --lcm-url and the key's), then, in this order, the shutdown
// handlers, the process's nice value, SCHED_FIFO in the realtime clock (before the bus opens,
// so that LCM's receive thread inherits it; in lockstep the loop runs at normal priority, and
// at SCHED_FIFO it would starve the logger), the bus, the key, the heartbeat and the RigBus
// that bounds every socket it receives on.
#pragma once

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>
#include <vector>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/priority.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {

struct ProcessOptions {
  std::string config_path = default_config_path();
  std::vector<std::string> config_overrides;
  std::string url;  ///< empty: [lcm] url
  AuthOptions auth;
};

/// --config, --set, --lcm-url and the key's options, into `o` (also for the bus's listeners,
/// ffrig-status and ffrig-view; `config_help` says what of the config they read).
inline void add_process_options(CLI::App& app, ProcessOptions& o,
                                const char* config_help = "rig configuration (TOML)") {
  app.add_option("--config", o.config_path, config_help);
  add_override_option(app, o.config_overrides);
  app.add_option("--lcm-url", o.url, "LCM provider URL (default: [lcm] url, host-only ttl=0)");
  add_auth_options(app, o.auth);
}

struct ProcessPriority {
  int nice = 0;              ///< 0: leave it (raise_priority)
  RealtimeRequest realtime;  ///< applied in the realtime clock only
};

/// A process's bus, key, heartbeat and RigBus, made in the order above; the heartbeat is not
/// started (the node is made first).
class ProcessBus {
 public:
  /// @param role "plant", "controller", "logger" or "tuner" (the heartbeat's process; the
  ///   messages say ffrig-<role>)
  ProcessBus(const LoadedConfig& config, const std::string& bus_url, const AuthOptions& options,
             const std::string& role, const ProcessPriority& priority)
      : process("ffrig-" + role),
        url(bus_url),
        lcm(open_with_priority(config, url, process, priority)),
        auth(auth_settings(config.process.lcm, options, config.path)),
        heartbeat(url, role, config.process.lcm.heartbeat_period, auth),
        bus(*lcm, url, config.process.lcm.bounds, process.c_str()) {}
  ProcessBus(const ProcessBus&) = delete;
  ProcessBus& operator=(const ProcessBus&) = delete;

  const std::string process;  ///< "ffrig-<role>", for messages (RigBus keeps its pointer)
  const std::string url;
  const std::unique_ptr<lcm::LCM> lcm;
  const AuthSettings auth;
  Heartbeat heartbeat;
  RigBus bus;

 private:
  static std::unique_ptr<lcm::LCM> open_with_priority(const LoadedConfig& config,
                                                      const std::string& url,
                                                      const std::string& process,
                                                      const ProcessPriority& priority) {
    install_shutdown_handlers();
    raise_priority(priority.nice, process.c_str());
    if (config.process.controller.clock == ClockMode::kRealtime)
      enter_realtime(priority.realtime, process.c_str());
    return open_bus(url);
  }
};

}  // namespace ffrig::rig
