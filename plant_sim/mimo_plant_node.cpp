#include "mimo_plant_node.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <sched.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/stage_output_t.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <ctime>
#include <memory>
#include <thread>

#include "ffrig/errors.hpp"

#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/kill_point.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "plant_faults.hpp"

namespace ffrig::rig {
namespace {

// How long the plant, at SCHED_FIFO, waits on its CPU for the axes' u(k) still missing once one
// has come, before it sleeps in ppoll (gather_rest). The six controllers send u(k) one after the
// other on two cores, about 20 us apart; a plant that sleeps between them is woken for the last
// one from the other CPU, and on the 2-core guest that wake (an interprocessor interrupt, a
// switch) took 25-37 us and a block/wake pair of its own per tick (perf sched timehist,
// docs/performance.md). 100 us, a fifth of a tick at 2 kHz, bounds what a controller that does not
// come (stalled, or stopped) costs the plant's CPU per sample.
constexpr std::int64_t kGatherSpinNs = 100'000;

}  // namespace

struct MimoPlantNode::Impl {
  // One axis: its bus, what it received for the sample the plant stands at, what it was answered.
  struct Axis {
    Axis(const PlantAxisBus& b, const AuthSettings& auth, const LcmSettings& lcm)
        : name(b.name),
          bus(b.bus),
          heartbeat(b.heartbeat),
          in(&b.bus->direct(channel::kPlantInput)),
          verifier(auth, "ffrig-plant", b.heartbeat, lcm.bounds) {}
    std::string name;
    RigBus* bus;
    Heartbeat* heartbeat;
    DirectChannel* in;  // u(k), read by the serving thread from its socket (direct_channel.hpp)
    Verifier verifier;
    Impl* node = nullptr;
    std::size_t index = 0;
    bool faulty = false;       // the fault points act on this axis ([plant_sim] fault_axes)
    bool has_u = false;        // u(next_k) of this axis is in
    std::int64_t u_utime = 0;  // of that u
    void on_input_thunk(const lcm_recv_buf_t* rb, const char*) noexcept {
      try {
        node->on_input(*this, rb);
      } catch (const std::exception& e) {
        heartbeat->count_decode_error();
        fmt::print(stderr, "ffrig-plant: error handling {} of axis {}: {}\n", channel::kPlantInput,
                   name, e.what());
      }
    }
    ffrig_lcm::plant_input_t msg{};
  };

  Impl(MimoPlant p, const std::vector<PlantAxisBus>& buses, const PlantSimSettings& ps,
       std::int64_t n, const AuthSettings& auth, const LcmSettings& lcm)
      : plant(std::move(p)),
        realization(static_cast<std::uint64_t>(ps.realization)),
        samples(n),
        faults(ps),
        stage_signer(auth) {
    if (buses.size() != plant.axes())
      throw ConfigError(
          fmt::format("{} axis buses for a {}-axis plant", buses.size(), plant.axes()));
    if (buses.empty() || buses.size() > static_cast<std::size_t>(Stage::MAX_AXES))
      throw ConfigError(fmt::format("a stage of {} axes: the rig's {} carries 1 to {}",
                                    buses.size(), channel::kStageOutput, int{Stage::MAX_AXES}));
    // Every axis's y(k) goes out in one message on axis 0's bus, read there by every axis's
    // controller (channels.hpp): one signed send a step instead of one per axis.
    stage_out = &buses.front().bus->sender(channel::kStageOutput);
    stage.n_axes = static_cast<std::int8_t>(buses.size());
    for (const std::string& name : ps.fault_axes)
      if (std::none_of(buses.begin(), buses.end(),
                       [&](const PlantAxisBus& b) { return b.name == name; })) {
        std::string names;
        for (const PlantAxisBus& b : buses) names += (names.empty() ? "" : ", ") + b.name;
        throw ConfigError(fmt::format(
            "[plant_sim] fault_axes: \"{}\" is not an axis of this stage (its axes: {})", name,
            names));
      }
    for (const PlantAxisBus& b : buses) {
      axes.push_back(std::make_unique<Axis>(b, auth, lcm));
      Axis& a = *axes.back();
      a.node = this;
      a.index = axes.size() - 1;
      a.faulty = ps.fault_axes.empty() || std::find(ps.fault_axes.begin(), ps.fault_axes.end(),
                                                    b.name) != ps.fault_axes.end();
      a.in->subscribe<Axis, &Axis::on_input_thunk>(&a, static_cast<int>(lcm.queue_capacity));
      fds.push_back({a.in->fd(), POLLIN, 0});
    }
    u.assign(axes.size(), 0.0);
    y.assign(axes.size(), 0.0);
    spin_gather = sched_getscheduler(0) == SCHED_FIFO;
  }

  // Handles the axes' sockets that ppoll found readable (`rc` > 0 of them); false if one failed.
  bool handle_polled(int rc) {
    for (std::size_t a = 0; a < fds.size() && rc > 0; ++a)
      if ((fds[a].revents & POLLIN) != 0 && axes[a]->in->handle_ready() < 0) {
        fmt::print(stderr, "ffrig-plant: LCM handle failed on axis {}'s bus\n", axes[a]->name);
        return false;
      }
    return true;
  }

  // At SCHED_FIFO: once some axes' u(next_k) are in, the rest are read as they come, the plant
  // yielding its CPU between looks (sched_yield: a controller queued on this CPU at the same
  // priority runs and sends its u) instead of sleeping in ppoll, for at most kGatherSpinNs.
  // Which u's are handled, and in which order per axis, is as before: no datum changes.
  bool gather_rest() {
    if (!spin_gather || arrived == 0) return true;
    const std::int64_t until = monotonic_ns() + kGatherSpinNs;
    while (arrived != 0 && !shutdown_requested() && monotonic_ns() < until) {
      sched_yield();
      timespec zero{0, 0};
      const int rc = ppoll(fds.data(), fds.size(), &zero, nullptr);
      if (rc < 0 && errno != EINTR) return false;
      if (rc > 0 && !handle_polled(rc)) return false;
    }
    return true;
  }

  void on_input(Axis& axis, const lcm_recv_buf_t* rb) {
    axis.heartbeat->count_received();
    const long size = axis.verifier.accept(rb, channel::kPlantInput);
    if (size < 0) return;
    ffrig_lcm::plant_input_t& m = axis.msg;
    if (m.decode(rb->data, 0, static_cast<int>(size)) < 0) {
      axis.heartbeat->count_decode_error();
      if (axis.heartbeat->decode_errors() <= 10)
        fmt::print(stderr, "ffrig-plant: a message on {} of axis {} does not decode\n",
                   channel::kPlantInput, axis.name);
      return;
    }
    if (m.task != task) {
      if (m.k != 0) {
        ignore(axis, "u(k) of task {} at k = {}: the task did not start at k = 0 here");
        return;
      }
      // An older task's u(0) (a late resend, a duplicate, a replay by a genuine sender) must not
      // restart the plant under the axes running the current task: they would never get their
      // y(k) again. Once the current task has run to its end, an older id starts (a new session
      // on a plant left running).
      if (m.task < task && next_k < samples) {
        ignore(axis, "u(0) of task {} (k = {}), older than the task the plant runs: not restarted");
        return;
      }
      begin_task(m.task);
    }
    if (m.k == next_k - 1 && next_k > 0 && !axis.has_u) {
      // This axis did not get y(k): answer it again without stepping the plant.
      answer_again(axis, m.utime);
      return;
    }
    if (m.k != next_k) {
      ignore(axis, m.k < next_k ? "an old u of task {} at k = {}: the plant does not step back"
                                : "u of task {} at k = {} ahead of the plant: not stepped over");
      return;
    }
    // Fault injection: the first send of this axis's u(k) lost on the way.
    if (axis.faulty && m.resend == 0 && !axis.has_u && faults.lose_u(task, next_k)) {
      injected(axis, next_k, "lost its first u(k)", "lose_u_at");
      return;
    }
    // u(next_k) of this axis (a resend before the step only refreshes its utime).
    u[axis.index] = m.u;
    axis.u_utime = m.utime;
    if (!axis.has_u) {
      axis.has_u = true;
      ++arrived;
    }
    if (arrived < axes.size()) return;
    kill_point.at(task, next_k);  // test-only (kill_point.hpp): dies before stepping
    plant.step(u.data(), y.data());
    ++next_k;
    arrived = 0;
    step_utime = utime_now();  // one stamp for every axis: the step's instant (agreed_t0)
    // One answer for every axis. The fault points act per axis as before: a stall delays the
    // answer (of every axis), a lost y leaves that axis's entry out, so that its controller's
    // repair runs and the others' do not.
    for (std::size_t a = 0; a < axes.size(); ++a) {
      Axis& ax = *axes[a];
      ax.has_u = false;
      stage.answered[a] = 0;
      if (ax.faulty && faults.stall(task, next_k - 1)) {
        injected(ax, next_k - 1, "delayed its answer to u(k)", "stall_at");
        std::this_thread::sleep_for(faults.stall_time());
      }
      if (ax.faulty && faults.lose_y(task, next_k - 1)) {
        injected(ax, next_k - 1, "lost its y(k)", "lose_y_at");
        continue;
      }
      stage.answered[a] = 1;
      stage.y[a] = y[a];
      stage.u_utime[a] = ax.u_utime;
    }
    send_stage(0);
    // The task's last sample answered: idle until the next task (a repeat is still answered).
    if (next_k == samples)
      for (auto& a : axes) a->heartbeat->set_state(state::kIdle);
  }

  void begin_task(std::int64_t t) {
    task = t;
    next_k = 0;
    arrived = 0;
    for (auto& a : axes) {
      a->has_u = false;
      a->heartbeat->set_task(t);
      a->heartbeat->set_state(state::kRunningTask);
    }
    plant.begin_task(static_cast<std::uint64_t>(t), realization);
  }

  // y(k) of `axis` again (its u(k) came twice: its answer was lost), in a message with its entry
  // only, so that no other axis takes a second answer.
  void answer_again(const Axis& axis, std::int64_t u_utime) {
    std::fill(std::begin(stage.answered), std::end(stage.answered), 0);
    stage.answered[axis.index] = 1;
    stage.y[axis.index] = y[axis.index];
    stage.u_utime[axis.index] = u_utime;
    send_stage(1);
  }

  // The stage's answer to (task, next_k - 1), if it answers some axis.
  void send_stage(std::int8_t repeated) {
    if (std::none_of(std::begin(stage.answered), std::end(stage.answered),
                     [](std::int8_t a) { return a != 0; }))
      return;
    stage.task = task;
    stage.k = next_k - 1;
    stage.utime = step_utime;
    stage.repeated = repeated;
    const int n = stage.encode(buffer.data(), 0, static_cast<int>(buffer.size()));
    if (n > 0)
      stage_signer.publish_encoded(*stage_out, channel::kStageOutput, buffer.data(),
                                   static_cast<std::size_t>(n), buffer.size());
  }

  // A fault injected for a test, named where it acted (test-only: the keys are empty in a lab).
  void injected(const Axis& axis, std::int64_t k, const char* what, const char* key) {
    fmt::print(stderr,
               "ffrig-plant: axis {}: fault injected at task {}, k = {}: {} ([plant_sim] {})\n",
               axis.name, task, k, what, key);
  }

  // `what` is a format string of (task, k); printed for the first 10 only (it allocates).
  void ignore(const Axis& axis, const char* what) {
    ++ignored;
    if (ignored <= 10)
      fmt::print(stderr,
                 "ffrig-plant: axis {}: ignored {} (the plant stands at k = {} of task {}); {} "
                 "so far\n",
                 axis.name, fmt::format(fmt::runtime(what), axis.msg.task, axis.msg.k), next_k,
                 task, ignored);
  }

  MimoPlant plant;
  std::uint64_t realization;
  std::int64_t samples;
  std::vector<std::unique_ptr<Axis>> axes;
  std::vector<pollfd> fds;  // every axis's u instance
  std::vector<double> u, y;
  std::int64_t task = -1, next_k = 0, ignored = 0;
  std::int64_t step_utime = 0;  // [us] when the plant stepped the sample last answered
  std::size_t arrived = 0;      // axes whose u(next_k) is in
  bool spin_gather = false;     // the process runs at SCHED_FIFO (gather_rest)
  PlantFaults faults;
  KillPoint kill_point{"ffrig-plant"};
  using Stage = ffrig_lcm::stage_output_t;
  lcm::LCM* stage_out = nullptr;  // FFRIG_STAGE_Y's port on axis 0's bus
  Signer stage_signer;            // one sender for every axis's answers (the rig's one key)
  Stage stage{};
  std::array<std::uint8_t, 256 + kTrailerBytes> buffer{};
};

MimoPlantNode::MimoPlantNode(MimoPlant plant, std::vector<PlantAxisBus> axes,
                             const PlantSimSettings& plant_sim, std::int64_t samples,
                             const AuthSettings& auth, const LcmSettings& lcm)
    : impl_(std::make_unique<Impl>(std::move(plant), axes, plant_sim, samples, auth, lcm)) {}
MimoPlantNode::~MimoPlantNode() = default;

bool MimoPlantNode::serve_until_shutdown() {
  std::vector<pollfd>& fds = impl_->fds;
  while (!shutdown_requested()) {
    timespec ts{0, 100'000'000};
    const int rc = ppoll(fds.data(), fds.size(), &ts, nullptr);
    if (rc < 0 && errno != EINTR) return false;
    if (rc > 0 && !impl_->handle_polled(rc)) return false;
    if (!impl_->gather_rest()) return false;
  }
  return true;
}

}  // namespace ffrig::rig
