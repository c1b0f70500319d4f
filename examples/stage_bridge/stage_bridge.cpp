// stage-bridge: the shape of the program that takes ffrig-plant's place in a lab with a real
// stage (README, "A real stage in place of ffrig-plant"). It answers every u(k) on FFRIG_PLANT_U
// once per (task, k) with the measured y(k) on FFRIG_PLANT_Y, repeats the answer for a resent
// u(k) without moving the stage twice, and beats on FFRIG_HEARTBEAT_PLANT so that the controller
// starts its tasks. Stage I/O is the one function to replace: here it is a 22 kg mass with
// exact zero-order-hold sampling, standing in for the drive's command and encoder read.
//
// Every message on the rig's bus is authenticated (README, "Security"): the bridge holds the
// rig's key and the session id, drops any u(k) that does not verify and signs every y(k).
//
// Built against the installed package (find_package(ffrig)); run it beside the other processes
// with `scripts/rig up --without plant`, then
//   stage-bridge --lcm-url URL --key-file ~/.config/ffrig/bus.key --session-id ID
// (ID: [lcm] session_id of the session's rig.toml).
#include <fmt/format.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>

#include <array>
#include <string>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"

namespace {

/// Stand-in for the stage: a rigid mass, u [N] held over one sample of Ts [s], y [m] read at
/// the sample instant. Replace apply_and_measure() with the drive and encoder of the stage.
class Stage {
 public:
  Stage(double mass, double ts) : mass_(mass), ts_(ts) {}
  void home() { x_ = v_ = 0.0; }
  double apply_and_measure(double u) {
    const double a = u / mass_;
    x_ += v_ * ts_ + 0.5 * a * ts_ * ts_;
    v_ += a * ts_;
    return x_;
  }

 private:
  double mass_, ts_, x_ = 0.0, v_ = 0.0;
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
      stage_.home();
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
  std::string url = "udpm://239.255.76.67:7667?ttl=0", key_file, session_id;
  for (int i = 1; i < argc; i += 2) {
    const std::string opt = argv[i];
    std::string* value = opt == "--lcm-url"      ? &url
                         : opt == "--key-file"   ? &key_file
                         : opt == "--session-id" ? &session_id
                                                 : nullptr;
    if (!value || i + 1 >= argc)
      throw ffrig::Error("usage: stage-bridge [--lcm-url URL] --key-file FILE --session-id ID");
    *value = argv[i + 1];
  }
  ffrig::rig::AuthSettings auth;
  auth.key = ffrig::rig::load_key_file(key_file);  // @throws AuthError naming the file
  auth.session = ffrig::rig::parse_session_id(session_id);
  ffrig::rig::install_shutdown_handlers();
  auto lcm = ffrig::rig::open_bus(url);
  ffrig::rig::Heartbeat heartbeat(url, "plant", 0.25, auth);
  Stage stage(22.0, 5e-4);
  ffrig::rig::RigBus bus(*lcm, url, {}, "stage-bridge");  // the default [lcm] max_* bounds
  Bridge bridge(bus, heartbeat, stage, auth);
  heartbeat.set_state(ffrig::rig::state::kIdle);
  heartbeat.start();
  fmt::print("stage-bridge: answering FFRIG_PLANT_U on {}\n",
             ffrig::rig::channel_url(url, ffrig::rig::channel::kPlantInput));
  return ffrig::rig::serve_until_shutdown(bus, "stage-bridge", url) ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("stage-bridge", run, argc, argv);
}
