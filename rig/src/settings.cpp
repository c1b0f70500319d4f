#include "ffrig/rig/settings.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "ffrig/config_file.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/enum_names.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig::rig {
namespace {

constexpr EnumName<ClockMode> kClockModeNames[] = {{ClockMode::kLockstep, "lockstep"},
                                                   {ClockMode::kRealtime, "realtime"}};
constexpr EnumName<NoThetaPolicy> kNoThetaPolicyNames[] = {{NoThetaPolicy::kWait, "wait"},
                                                           {NoThetaPolicy::kRepeat, "repeat"},
                                                           {NoThetaPolicy::kStop, "stop"}};

ProcessSettings from_table(const toml::table& root, const std::string& source) {
  ProcessSettings p;
  constexpr double kLong = 86400.0;

  TomlSection lcm(root, "lcm", source);
  if (const toml::node* n = lcm.string("url", p.lcm.url)) {
    if (p.lcm.url.find("://") == std::string::npos)
      lcm.fail(*n, "url: expected a provider URL such as udpm://239.255.76.67:7667?ttl=0");
  }
  lcm.integer("recv_buf_size", p.lcm.recv_buf_size, 0, std::int64_t{1} << 30);
  lcm.integer("queue_capacity", p.lcm.queue_capacity, 1, 100000000);
  lcm.number("heartbeat_period", p.lcm.heartbeat_period, 0.01, 60.0);
  lcm.string("key_file", p.lcm.key_file);
  if (const toml::node* n = lcm.string("session_id", p.lcm.session_id)) {
    try {
      parse_session_id(p.lcm.session_id);
    } catch (const AuthError& e) {
      lcm.fail(*n, std::string("session_id: ") + e.what());
    }
  }
  // Bounds of received length fields: below 2^31 / 8 so that no count times 8 bytes overflows.
  constexpr std::int64_t kMaxCount = std::int64_t{1} << 27;
  lcm.integer("max_n_theta", p.lcm.bounds.max_n_theta, 1, 4096);
  lcm.integer("max_basis_length", p.lcm.bounds.max_basis_length, 1, 1 << 20);
  lcm.integer("max_samples", p.lcm.bounds.max_samples, 10, kMaxCount);
  lcm.integer("max_string_bytes", p.lcm.bounds.max_string_bytes, 256, 1 << 24);
  lcm.integer("max_warnings", p.lcm.bounds.max_warnings, 0, 1 << 16);
  lcm.check_no_unknown_keys();

  TomlSection ctl(root, "controller", source);
  std::string clock = clock_mode_name(p.controller.clock);
  ctl.string("clock", clock, names_in(kClockModeNames));
  p.controller.clock = parse_in(kClockModeNames, clock, "clock");
  std::string policy = no_theta_policy_name(p.controller.no_theta);
  ctl.string("no_theta", policy, names_in(kNoThetaPolicyNames));
  p.controller.no_theta = parse_in(kNoThetaPolicyNames, policy, "no_theta policy");
  ctl.number("theta_timeout", p.controller.theta_timeout, 0.001, kLong);
  ctl.number("plant_timeout", p.controller.plant_timeout, 0.001, 60.0);
  ctl.number("resend_after", p.controller.resend_after, 0.0001, 60.0);
  if (const toml::node* n = ctl.get("max_overruns"))
    ctl.fail(*n,
             "max_overruns: removed: in the realtime clock the controller waits for a late y(k) "
             "and its data stay exact, so late ticks no longer make a task unusable (README, "
             "\"The realtime clock\"); delete the key");
  ctl.strings("wait_for", p.controller.wait_for, {"plant", "logger", "tuner"});
  ctl.number("startup_timeout", p.controller.startup_timeout, 0.0, kLong);
  ctl.integer("realtime_priority", p.controller.realtime_priority, 0, 99);
  ctl.boolean("lock_memory", p.controller.lock_memory);
  ctl.integer("cpu", p.controller.cpu, -1, 4095);
  ctl.string("summary", p.controller.summary);
  ctl.number("task_file_timeout", p.controller.task_file_timeout, 0.0, kLong);
  ctl.number("end_resend_after", p.controller.end_resend_after, 0.001, 60.0);
  ctl.number("theta_reask_after", p.controller.theta_reask_after, 0.001, kLong);
  ctl.boolean("frozen", p.controller.frozen);
  ctl.check_no_unknown_keys();

  TomlSection logger(root, "logger", source);
  if (const toml::node* n = logger.string("dir", p.logger.dir)) {
    if (p.logger.dir.empty()) logger.fail(*n, "dir: must not be empty");
  }
  logger.integer("nice", p.logger.nice, 0, 19);  // never above the loop (README)
  logger.integer("realtime_priority", p.logger.realtime_priority, 0, 98);
  logger.number("repair_timeout", p.logger.repair_timeout, 0.0, kLong);
  logger.number("repair_interval", p.logger.repair_interval, 0.001, 60.0);
  logger.check_no_unknown_keys();

  TomlSection tuner(root, "tuner", source);
  tuner.boolean("verify_checksum", p.tuner.verify_checksum);
  tuner.number("live_idle_timeout", p.tuner.live_idle_timeout, 0.01, kLong);
  tuner.integer("nice", p.tuner.nice, 0, 19);
  tuner.integer("realtime_priority", p.tuner.realtime_priority, 0, 98);
  tuner.integer("max_file_bytes", p.tuner.max_file_bytes, 1024, std::int64_t{1} << 40);
  tuner.number("read_timeout", p.tuner.read_timeout, 0.01, kLong);
  tuner.check_no_unknown_keys();

  TomlSection plant(root, "plant_sim", source);
  plant.integer("realization", p.plant_sim.realization, 0,
                std::numeric_limits<std::int64_t>::max());
  plant.integer("realtime_priority", p.plant_sim.realtime_priority, 0, 99);
  plant.boolean("lock_memory", p.plant_sim.lock_memory);
  plant.integer("cpu", p.plant_sim.cpu, -1, 4095);
  auto sample_indices = [&plant](const char* key, std::vector<std::int64_t>& out) {
    std::vector<double> ks;
    if (!plant.numbers(key, ks)) return;
    for (double k : ks) {
      if (!(k >= 0 && k < 1e12 && k == std::floor(k)))
        plant.fail(*plant.get(key), fmt::format("{}: {} is not a sample index k >= 0", key, k));
      out.push_back(static_cast<std::int64_t>(k));
    }
  };
  sample_indices("stall_at", p.plant_sim.stall_at);
  sample_indices("lose_u_at", p.plant_sim.lose_u_at);
  sample_indices("lose_y_at", p.plant_sim.lose_y_at);
  plant.number("stall_ms", p.plant_sim.stall_ms, 0.0, 10000.0);
  plant.check_no_unknown_keys();

  // The logger and the tuner may be real-time, but never above (or level with) the loop.
  const int loop = std::min(p.controller.realtime_priority, p.plant_sim.realtime_priority);
  for (auto [section, priority] :
       {std::pair<TomlSection*, int>{&logger, p.logger.realtime_priority},
        {&tuner, p.tuner.realtime_priority}})
    if (priority > 0 && priority >= loop)
      section->fail_key("realtime_priority",
                        fmt::format("{} is not below the loop's SCHED_FIFO priority {} "
                                    "([controller] / [plant_sim] realtime_priority); it must never "
                                    "run above the loop (0 keeps it at normal priority)",
                                    priority, loop));
  return p;
}

}  // namespace

const char* clock_mode_name(ClockMode mode) { return name_in(kClockModeNames, mode, "lockstep"); }

const char* no_theta_policy_name(NoThetaPolicy policy) {
  return name_in(kNoThetaPolicyNames, policy);
}

ProcessSettings parse_process_settings(const std::string& text, const std::string& source) {
  return from_table(parse_toml_text(text, source), source);
}

LoadedConfig load_config(const std::string& path, const std::vector<std::string>& overrides) {
  LoadedConfig c;
  c.path = path;
  const toml::table root = load_toml_with_overrides(path, overrides);
  c.rig = rig_config_from_toml(root, path);  // the core sections first, as ffrig-session reads them
  c.process = from_table(root, path);
  // The rig's own messages must pass its own bounds.
  const MessageBounds& b = c.process.lcm.bounds;
  if (static_cast<std::int64_t>(c.rig.samples) > b.max_samples)
    throw ConfigError(fmt::format("{}: [rig] samples = {} exceeds [lcm] max_samples = {}", path,
                                  c.rig.samples, b.max_samples));
  if (static_cast<std::int64_t>(c.rig.basis.size()) > b.max_n_theta)
    throw ConfigError(fmt::format("{}: [basis] has {} functions, more than [lcm] max_n_theta = {}",
                                  path, c.rig.basis.size(), b.max_n_theta));
  if (static_cast<std::int64_t>(c.rig.basis.max_length()) > b.max_basis_length)
    throw ConfigError(
        fmt::format("{}: [basis] has a function of {} taps, more than [lcm] max_basis_length = {}",
                    path, c.rig.basis.max_length(), b.max_basis_length));
  return c;
}

}  // namespace ffrig::rig
