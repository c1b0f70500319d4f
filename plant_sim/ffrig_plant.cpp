// ffrig-plant: answers each u(k) on FFRIG_PLANT_U with y(k) on FFRIG_PLANT_Y, stepping the core's
// PlantEmulator (true system and noise from the config). A new task id restarts the plant from
// rest with the noise stream of (seed, realization, task), so any task is reproducible alone.
// In a real lab this process is replaced by the bridge to the stage.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>

#include <array>

#include "ffrig/config_file.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {
namespace {

class PlantNode {
 public:
  PlantNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat,
            const AuthSettings& auth)
      : lcm_(lcm),
        heartbeat_(heartbeat),
        signer_(auth),
        verifier_(auth, "ffrig-plant", &heartbeat),
        plant_(true_plant(config.rig), config.rig.noise, config.rig.feedback, config.rig.seed),
        realization_(static_cast<std::uint64_t>(config.process.plant_sim.realization)) {
    lcm::Subscription* s = lcm_.subscribe(channel::kPlantInput, &PlantNode::on_input, this);
    s->setQueueCapacity(static_cast<int>(config.process.lcm.queue_capacity));
  }

  // Allocation-free: decodes into a member, encodes into a member buffer. Nothing escapes.
  void on_input(const lcm::ReceiveBuffer* rb, const std::string&) noexcept {
    try {
      answer(rb);
    } catch (const std::exception& e) {
      heartbeat_.count_decode_error();
      fmt::print(stderr, "ffrig-plant: error handling {}: {}\n", channel::kPlantInput, e.what());
    }
  }

 private:
  void answer(const lcm::ReceiveBuffer* rb) {
    heartbeat_.count_received();
    const long size = verifier_.accept(rb, channel::kPlantInput);
    if (size < 0) return;
    if (in_.decode(rb->data, 0, static_cast<int>(size)) < 0) {
      heartbeat_.count_decode_error();
      if (heartbeat_.decode_errors() <= 10)
        fmt::print(stderr, "ffrig-plant: a message on {} does not decode as plant_input_t\n",
                   channel::kPlantInput);
      return;
    }
    if (in_.task != task_) {
      task_ = in_.task;
      next_k_ = 0;
      plant_.begin_task(static_cast<std::uint64_t>(task_), realization_);
      heartbeat_.set_task(task_);
      heartbeat_.set_state("running task");
    }
    if (in_.k == next_k_ - 1 && next_k_ > 0) {
      // The controller did not get y(k): answer again without stepping the plant.
      out_.repeated = 1;
    } else if (in_.k < next_k_) {
      ++stale_;  // an old u(k) (reordered or replayed): the plant does not step backwards
      return;
    } else {
      if (in_.k > next_k_) {
        heartbeat_.count_lost(in_.k - next_k_);  // u(k) lost on the way: counted, stepped over
        if (reported_gaps_++ < 10)
          fmt::print(stderr, "ffrig-plant: task {}: u(k) for k = {}..{} never arrived on {}\n",
                     task_, next_k_, in_.k - 1, channel::kPlantInput);
      }
      out_.y = plant_.respond(in_.u);
      out_.repeated = 0;
      next_k_ = in_.k + 1;
    }
    out_.task = in_.task;
    out_.k = in_.k;
    out_.u_utime = in_.utime;
    out_.utime = utime_now();
    const int n = out_.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
    if (n > 0)
      signer_.publish_encoded(lcm_, channel::kPlantOutput, buffer_.data(),
                              static_cast<std::size_t>(n), buffer_.size());
  }

  lcm::LCM& lcm_;
  Heartbeat& heartbeat_;
  Signer signer_;
  Verifier verifier_;
  PlantEmulator plant_;
  std::uint64_t realization_;
  ffrig_lcm::plant_input_t in_{};
  ffrig_lcm::plant_output_t out_{};
  std::array<std::uint8_t, 128 + kTrailerBytes> buffer_{};
  std::int64_t task_ = -1;
  std::int64_t next_k_ = 0;
  std::int64_t stale_ = 0;
  int reported_gaps_ = 0;
};

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-plant: the emulated stage. Answers each u(k) on FFRIG_PLANT_U with y(k) on "
      "FFRIG_PLANT_Y (true system and noise from the config; noise seeded per task)."};
  std::string config_path = default_config_path();
  std::string url;
  AuthOptions auth_options;
  app.add_option("--config", config_path, "rig configuration (TOML)");
  app.add_option("--lcm-url", url, "LCM provider URL (default: [lcm] url, host-only ttl=0)");
  add_auth_options(app, auth_options);
  CLI11_PARSE(app, argc, argv);

  const LoadedConfig config = load_config(config_path);
  const std::string bus = bus_url(config.process.lcm, url);
  install_shutdown_handlers();
  auto lcm = open_bus(bus);
  const AuthSettings auth = auth_settings(config.process.lcm, auth_options, config.path);
  Heartbeat heartbeat(bus, "plant", config.process.lcm.heartbeat_period, auth);
  PlantNode node(config, *lcm, heartbeat, auth);
  heartbeat.set_state("idle");
  heartbeat.start();
  fmt::print("ffrig-plant: {} plant, noise lambda {} m, seed {}, realization {}, bus {}\n",
             config.rig.plant_form == PlantForm::kExact ? "exact" : "configured",
             config.rig.noise.lambda, config.rig.seed, config.process.plant_sim.realization, bus);
  std::fflush(stdout);
  if (!serve_until_shutdown(*lcm, "ffrig-plant", bus)) return 3;
  heartbeat.set_state("stopped");
  fmt::print("ffrig-plant: shut down\n");
  return 0;
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-plant", ffrig::rig::run, argc, argv);
}
