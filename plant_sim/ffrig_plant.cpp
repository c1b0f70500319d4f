// ffrig-plant: the program; the node is plant_node.hpp. Options, bus, heartbeat, node.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/process_start.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/shutdown.hpp"

#include "mimo_plant_node.hpp"
#include "plant_node.hpp"

#include "ffrig/rig/mimo_rig.hpp"

namespace ffrig::rig {
namespace {

// A multi-axis config: one coupled plant answering every axis on its axis's bus.
int run_multi_axis(const ProcessOptions& options) {
  const MimoRig rig = load_mimo_rig(options.config_path, options.config_overrides);
  const auto& ps = rig.process.plant_sim;
  const std::string base = bus_url(rig.process.lcm, options.url);
  std::vector<std::unique_ptr<ProcessBus>> processes;
  std::vector<PlantAxisBus> buses;
  for (std::size_t a = 0; a < rig.size(); ++a) {
    processes.push_back(std::make_unique<ProcessBus>(
        rig.axes[a], axis_bus_url(base, a), options.auth, "plant",
        ProcessPriority{0, {ps.realtime_priority, ps.lock_memory, ps.cpu}}));
    buses.push_back({rig.name(a), &processes.back()->bus, &processes.back()->heartbeat});
  }
  MimoPlantNode node(
      MimoPlant(*rig.model.true_plant, rig.model.feedback, rig.noise, rig.seed, rig.extended_plant),
      buses, ps, static_cast<std::int64_t>(rig.samples), processes[0]->auth, rig.process.lcm);
  for (auto& p : processes) {
    p->heartbeat.set_state(state::kIdle);
    p->heartbeat.start();
  }
  for (std::size_t a = 0; a < rig.size(); ++a)
    fmt::print("ffrig-plant: axis {} of {}: noise lambda {} m, bus {}\n", rig.name(a), rig.size(),
               rig.noise.lambda[a], processes[a]->url);
  fmt::print("ffrig-plant: {}-axis coupled stage, seed {}, realization {}\n", rig.size(), rig.seed,
             ps.realization);
  std::fflush(stdout);
  if (!node.serve_until_shutdown()) return 3;
  for (auto& p : processes) p->heartbeat.set_state(state::kStopped);
  fmt::print("ffrig-plant: shut down\n");
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-plant: the emulated stage. Answers each u(k) on FFRIG_PLANT_U with y(k) on "
      "FFRIG_PLANT_Y (true system and noise from the config; noise seeded per task); a "
      "multi-axis stage steps once every axis's u(k) is in and answers every axis in one "
      "FFRIG_STAGE_Y on axis 0's bus."};
  ProcessOptions options;
  add_process_options(app, options);
  CLI11_PARSE(app, argc, argv);
  if (is_multi_axis_config(options.config_path, options.config_overrides))
    return run_multi_axis(options);

  const LoadedConfig config = load_config(options.config_path, options.config_overrides);
  const std::string bus = bus_url(config.process.lcm, options.url);
  const auto& ps = config.process.plant_sim;
  // u and y each on a port of their own (bus.hpp).
  ProcessBus process(config, bus, options.auth, "plant",
                     {0, {ps.realtime_priority, ps.lock_memory, ps.cpu}});
  RigBus& rig_bus = process.bus;
  Heartbeat& heartbeat = process.heartbeat;
  PlantNode node(config, rig_bus, heartbeat, process.auth);
  heartbeat.set_state(state::kIdle);
  heartbeat.start();
  fmt::print(
      "ffrig-plant: {} plant, noise lambda {} m, seed {}, realization {}, bus {} (u on {})\n",
      config.rig.plant_form == PlantForm::kExact ? "exact" : "configured", config.rig.noise.lambda,
      config.rig.seed, config.process.plant_sim.realization, bus,
      channel_url(bus, channel::kPlantInput));
  std::fflush(stdout);
  if (!serve_until_shutdown(rig_bus, "ffrig-plant", bus)) return 3;
  heartbeat.set_state(state::kStopped);
  fmt::print("ffrig-plant: shut down\n");
  return 0;
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-plant", ffrig::rig::run, argc, argv);
}
