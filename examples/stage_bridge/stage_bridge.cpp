// stage-bridge: the shape of the program that takes ffrig-plant's place in a lab with a real
// stage (README, "A real stage in place of ffrig-plant"). It answers every u(k) on FFRIG_PLANT_U
// once per (task, k) with the measured y(k) on FFRIG_PLANT_Y, repeats the answer for a resent
// u(k) without moving the stage twice, and beats on FFRIG_HEARTBEAT_PLANT so that the controller
// starts its tasks. Stage I/O is the one class to replace (Stage below).
//
// The stand-in stage here is the config's own true system ([plant]) with the config's noise
// ([noise], [rig] seed), stepped by ffrig's PlantEmulator: the system the tuner's model set and
// the feedback checks of the config describe, so a session tunes with it as it does with
// ffrig-plant. (An earlier stand-in, a bare 22 kg mass with zero-order-hold sampling and no
// noise, is outside that model set: it has a factor (1 + q^-1) / 2 that no acceleration-and-snap
// feedforward has, the tuner fitted a negative snap coefficient and refused every update as
// an unstable (Cfb + Cff(theta))^-1.) With a real stage, [plant] is your model of it
// (form = "custom") and the noise is the stage's own.
//
// Every message on the rig's bus is authenticated (README, "Security"): the bridge holds the
// rig's key and the session id ([lcm] key_file and session_id of the config), drops any u(k)
// that does not verify and signs every y(k).
//
//   stage-bridge --config SESSION/rig.toml [--lcm-url URL] [--ready-file PATH]
//     [--key-file FILE] [--session-id ID]   (default: [lcm] key_file, session_id of the config)
// examples/stage_bridge/run.sh runs a whole session with it (logger, tuner, bridge, controller).
#include <fmt/format.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>

#include <array>
#include <string>

#include "ffrig/plant.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/ready_file.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "ffrig/rig_config.hpp"

namespace {

/// Stand-in for the stage: home() brings it to rest at the start of a task, apply_and_measure()
/// applies u(k) [N] and returns y(k) [m]. Replace both with the drive and the encoder of the
/// stage. Here: the config's true system and noise (the noise of task t is ffrig-plant's).
class Stage {
 public:
  explicit Stage(const ffrig::rig::LoadedConfig& config)
      : emulator_(ffrig::true_plant(config.rig), config.rig.noise, config.rig.feedback,
                  config.rig.seed, ffrig::extended_plant(config.rig)),
        realization_(static_cast<std::uint64_t>(config.process.plant_sim.realization)) {}
  void home(std::int64_t task) {
    emulator_.begin_task(static_cast<std::uint64_t>(task), realization_);
  }
  double apply_and_measure(double u) { return emulator_.respond(u); }

 private:
  ffrig::PlantEmulator emulator_;
  std::uint64_t realization_;
};

class Bridge {
 public:
  // u and y each travel on a port of their own (ffrig/rig/bus.hpp, RigBus).
  Bridge(ffrig::rig::RigBus& bus, ffrig::rig::Heartbeat& heartbeat, Stage& stage,
         const ffrig::rig::AuthSettings& auth)
      : lcm_(bus.sender(ffrig::rig::channel::kPlantOutput)),  // y: published only
        heartbeat_(heartbeat),
        stage_(stage),
        signer_(auth),
        verifier_(auth, "stage-bridge", &heartbeat) {
    bus.of(ffrig::rig::channel::kPlantInput)
        .subscribe(ffrig::rig::channel::kPlantInput, &Bridge::on_input, this);
  }

  void on_input(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    const long size = verifier_.accept(rb, channel);  // forged or replayed: refused and counted
    if (size < 0) return;
    if (in_.decode(rb->data, 0, static_cast<int>(size)) < 0) {
      heartbeat_.count_decode_error();
      return;
    }
    heartbeat_.count_received();
    if (in_.task != task_) {  // a new task starts from rest
      task_ = in_.task;
      next_k_ = 0;
      stage_.home(task_);
      heartbeat_.set_task(task_);
    }
    if (in_.k == next_k_ - 1) {
      out_.repeated = 1;  // the controller missed y(k): the same answer, the stage not stepped
    } else if (in_.k == next_k_) {
      out_.y = stage_.apply_and_measure(in_.u);
      out_.repeated = 0;
      ++next_k_;
    } else {
      return;  // out of order: a stage cannot step backwards or skip; the controller resends
    }
    out_.task = in_.task;
    out_.k = in_.k;
    out_.u_utime = in_.utime;
    out_.utime = ffrig::rig::utime_now();
    const int n = out_.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
    if (n > 0)
      signer_.publish_encoded(lcm_, ffrig::rig::channel::kPlantOutput, buffer_.data(),
                              static_cast<std::size_t>(n), buffer_.size());
  }

 private:
  lcm::LCM& lcm_;  // y goes out here
  ffrig::rig::Heartbeat& heartbeat_;
  Stage& stage_;
  ffrig::rig::Signer signer_;
  ffrig::rig::Verifier verifier_;
  ffrig_lcm::plant_input_t in_{};
  ffrig_lcm::plant_output_t out_{};
  std::array<std::uint8_t, 128 + ffrig::rig::kTrailerBytes> buffer_{};
  std::int64_t task_ = -1, next_k_ = 0;
};

int run(int argc, char** argv) {
  std::string config_path, url, ready_file;
  ffrig::rig::AuthOptions auth_options;
  for (int i = 1; i < argc; i += 2) {
    const std::string opt = argv[i];
    std::string* value = opt == "--config"       ? &config_path
                         : opt == "--lcm-url"    ? &url
                         : opt == "--ready-file" ? &ready_file
                         : opt == "--key-file"   ? &auth_options.key_file
                         : opt == "--session-id" ? &auth_options.session_id
                                                 : nullptr;
    if (!value || i + 1 >= argc)
      throw ffrig::Error(
          "usage: stage-bridge --config RIG.toml [--lcm-url URL] [--ready-file PATH] "
          "[--key-file FILE] [--session-id ID]");
    *value = argv[i + 1];
  }
  if (config_path.empty())
    throw ffrig::Error("--config RIG.toml is required (the session's rig.toml)");
  // The session's config: bus, key, session id, heartbeat period, and the stand-in's system.
  const ffrig::rig::LoadedConfig config = ffrig::rig::load_config(config_path);
  const std::string bus = ffrig::rig::bus_url(config.process.lcm, url);
  const ffrig::rig::AuthSettings auth =
      ffrig::rig::auth_settings(config.process.lcm, auth_options, config.path);
  ffrig::rig::install_shutdown_handlers();
  auto lcm = ffrig::rig::open_bus(bus);
  ffrig::rig::Heartbeat heartbeat(bus, "plant", config.process.lcm.heartbeat_period, auth);
  Stage stage(config);
  ffrig::rig::RigBus rig_bus(*lcm, bus, config.process.lcm.bounds, "stage-bridge");
  Bridge bridge(rig_bus, heartbeat, stage, auth);
  heartbeat.set_state(ffrig::rig::state::kIdle);
  heartbeat.start();
  fmt::print("stage-bridge: answering FFRIG_PLANT_U on {} (stand-in stage: the [plant] of {})\n",
             ffrig::rig::channel_url(bus, ffrig::rig::channel::kPlantInput), config.path);
  std::fflush(stdout);
  ffrig::rig::announce_ready(ready_file, "stage-bridge", bus);
  if (!ffrig::rig::serve_until_shutdown(rig_bus, "stage-bridge", bus)) return 3;
  fmt::print("stage-bridge: shut down\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("stage-bridge", run, argc, argv);
}
