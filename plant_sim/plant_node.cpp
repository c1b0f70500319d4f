// ffrig-plant: answers each u(k) on FFRIG_PLANT_U with y(k) on FFRIG_PLANT_Y, stepping the core's
// PlantEmulator (true system and noise from the config). A new task id restarts the plant from
// rest with the noise stream of (seed, realization, task), so any task is reproducible alone.
// In a real lab this process is replaced by the bridge to the stage.
//
// Each (task, k) steps the plant exactly once and in order: u(k) is applied only when the plant
// stands at k. A repeat of the last u is answered again without stepping (the controller missed
// y); any other u (old, ahead of the plant, or a task that does not start at k = 0) is counted
// and not answered, so the emulator can never run a step behind or ahead of the controller,
// which re-sends u(k) until it gets y(k) (README, "The realtime clock").
#include "plant_node.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>

#include <algorithm>
#include <array>
#include <thread>

#include "ffrig/errors.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/kill_point.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/settings.hpp"
#include "plant_faults.hpp"

namespace ffrig::rig {
namespace {

class PlantNodeImpl {
 public:
  /// Publishes y on `out`; u comes to on_input (subscribed by the constructors below).
  PlantNodeImpl(const LoadedConfig& config, lcm::LCM& out, Heartbeat& heartbeat,
                const AuthSettings& auth)
      : lcm_(out),
        heartbeat_(heartbeat),
        signer_(auth),
        verifier_(auth, "ffrig-plant", &heartbeat, config.process.lcm.bounds),
        plant_(true_plant(config.rig), config.rig.noise, config.rig.feedback, config.rig.seed,
               extended_plant(config.rig)),
        realization_(static_cast<std::uint64_t>(config.process.plant_sim.realization)),
        samples_(static_cast<std::int64_t>(config.rig.samples)),
        faults_(config.process.plant_sim) {
    if (!config.process.plant_sim.fault_axes.empty())
      throw ConfigError(config.path +
                        ": [plant_sim] fault_axes names axes of a multi-axis stage; this stage "
                        "has one axis (leave it out)");
  }

  // Allocation-free: decodes into a member, encodes into a member buffer. Nothing escapes.
  void on_input(const lcm_recv_buf_t* rb, const char*) noexcept {
    try {
      answer(rb);
    } catch (const std::exception& e) {
      heartbeat_.count_decode_error();
      fmt::print(stderr, "ffrig-plant: error handling {}: {}\n", channel::kPlantInput, e.what());
    }
  }

 private:
  void answer(const lcm_recv_buf_t* rb) {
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
      if (in_.k != 0) {
        // A task starts from rest at k = 0; joining one midway would answer with a wrong y.
        ignore("u(k) of task {} at k = {}: the task did not start at k = 0 here");
        return;
      }
      task_ = in_.task;
      next_k_ = 0;
      plant_.begin_task(static_cast<std::uint64_t>(task_), realization_);
      heartbeat_.set_task(task_);
      heartbeat_.set_state(state::kRunningTask);
    }
    if (in_.k == next_k_ - 1 && next_k_ > 0) {
      // The controller did not get y(k): answer again without stepping the plant.
      out_.repeated = 1;
    } else if (in_.k != next_k_) {
      // Old (reordered, replayed) or ahead of the plant (u(next_k) was lost; the controller never
      // sends it, it re-sends u(next_k)): stepping over would leave the plant a step behind.
      ignore(in_.k < next_k_ ? "an old u of task {} at k = {}: the plant does not step backwards"
                             : "u of task {} at k = {} ahead of the plant: not stepped over");
      return;
    } else {
      // Fault injection ([plant_sim] lose_u_at, stall_at, lose_y_at in fault_tasks): a first
      // send of u(k) lost on the way, an answer delayed, a y(k) lost on the way.
      if (in_.resend == 0 && faults_.lose_u(in_.task, in_.k)) return;
      kill_point_.at(in_.task, in_.k);  // test-only (kill_point.hpp): dies before answering
      if (faults_.stall(in_.task, in_.k)) std::this_thread::sleep_for(faults_.stall_time());
      out_.y = plant_.respond(in_.u);
      out_.repeated = 0;
      next_k_ = in_.k + 1;
      // The task's last sample answered: idle until the next task (a finished session's plant
      // is not "running task", issue 29); a repeat of this u is still answered.
      if (next_k_ == samples_) heartbeat_.set_state(state::kIdle);
      if (faults_.lose_y(in_.task, in_.k)) return;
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

  // `what` is a format string of (task, k); printed for the first 10 only (it allocates).
  void ignore(const char* what) {
    ++ignored_;
    if (ignored_ <= 10)
      fmt::print(stderr,
                 "ffrig-plant: ignored {} (the plant stands at k = {} of task {}); {} so far\n",
                 fmt::format(fmt::runtime(what), in_.task, in_.k), next_k_, task_, ignored_);
  }

  lcm::LCM& lcm_;  // y goes out here
  Heartbeat& heartbeat_;
  Signer signer_;
  Verifier verifier_;
  PlantEmulator plant_;
  std::uint64_t realization_;
  std::int64_t samples_;  // of a task: after the last, the plant is idle
  ffrig_lcm::plant_input_t in_{};
  ffrig_lcm::plant_output_t out_{};
  std::array<std::uint8_t, 128 + kTrailerBytes> buffer_{};
  std::int64_t task_ = -1;
  std::int64_t next_k_ = 0;
  std::int64_t ignored_ = 0;
  PlantFaults faults_;
  KillPoint kill_point_{"ffrig-plant"};
};

}  // namespace

struct PlantNode::Impl : PlantNodeImpl {
  using PlantNodeImpl::PlantNodeImpl;
};

PlantNode::PlantNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat,
                     const AuthSettings& auth)
    : impl_(std::make_unique<Impl>(config, lcm, heartbeat, auth)) {
  subscribe_c<PlantNodeImpl, &PlantNodeImpl::on_input>(
      lcm, channel::kPlantInput, impl_.get(), static_cast<int>(config.process.lcm.queue_capacity));
}
PlantNode::PlantNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat,
                     const AuthSettings& auth)
    : impl_(std::make_unique<Impl>(config, bus.sender(channel::kPlantOutput), heartbeat, auth)) {
  // u(k) read by the serving thread from its socket (direct_channel.hpp: one wake-up a sample).
  bus.direct(channel::kPlantInput)
      .subscribe<PlantNodeImpl, &PlantNodeImpl::on_input>(
          impl_.get(), static_cast<int>(config.process.lcm.queue_capacity));
}
PlantNode::~PlantNode() = default;

}  // namespace ffrig::rig
