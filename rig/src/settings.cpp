#include "ffrig/rig/settings.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <toml++/toml.h>
#include <algorithm>
#include <deque>
#include <stdexcept>

#include "ffrig/config_file.hpp"
#include "ffrig/config_overrides.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/rig/process_keys.hpp"
#include "ffrig/toml_section.hpp"

namespace ffrig::rig {
namespace {

// The process sections, each key as process_keys.cpp describes it; unknown keys refused.
ProcessSettings from_table(const toml::table& root, const std::string& source) {
  ProcessSettings p;
  std::deque<TomlSection> sections;  // kept: the checks across sections below name their keys
  for (const ProcessSectionInfo& info : process_sections()) {
    TomlSection& section = sections.emplace_back(root, info.name, source);
    for (const ProcessKeyInfo& key : info.keys) key.read(section, p);
    section.check_no_unknown_keys();
  }
  auto named = [&sections](const std::string& name) -> TomlSection& {
    for (std::size_t i = 0; i < sections.size(); ++i)
      if (name == process_sections()[i].name) return sections[i];
    throw std::logic_error("no process section [" + name + "]");
  };
  TomlSection& logger = named("logger");
  TomlSection& tuner = named("tuner");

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

const char* clock_mode_name(ClockMode mode) {
  return mode == ClockMode::kRealtime ? "realtime" : "lockstep";
}

const char* no_theta_policy_name(NoThetaPolicy policy) {
  switch (policy) {
    case NoThetaPolicy::kWait:
      return "wait";
    case NoThetaPolicy::kRepeat:
      return "repeat";
    case NoThetaPolicy::kStop:
      return "stop";
  }
  return "?";
}

ProcessSettings parse_process_settings(const std::string& text, const std::string& source) {
  return from_table(parse_toml_text(text, source), source);
}

LoadedConfig load_config(const std::string& path, const std::vector<std::string>& overrides) {
  LoadedConfig c;
  c.path = path;
  const toml::table root = load_toml_with_overrides(path, overrides);
  c.rig = rig_config_from_toml(root, path);  // the core sections first, as ffrig-session reads them
  // A one-axis [[axes]] file is the one-axis stage it describes (mimo_config.hpp): today's rig.
  if (c.rig.mimo && c.rig.mimo->size() == 1) c.rig = single_axis_config(c.rig);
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
