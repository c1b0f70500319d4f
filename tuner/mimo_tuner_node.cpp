#include "mimo_tuner_node.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <cerrno>
#include <ctime>
#include <iostream>
#include <map>
#include <optional>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_estimator.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/mimo_axis.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "ffrig/rig/task_file_reader.hpp"
#include "ffrig/session.hpp"
#include "live_tasks.hpp"
#include "mimo_task.hpp"

namespace ffrig::rig {

struct MimoTunerNode::Impl {
  // One axis: its bus, its reader, its logger's folder, and what it was answered per task.
  struct Axis {
    Axis(const TunerAxisBus& b, const AuthSettings& auth, const MessageBounds& bounds)
        : bus(b.bus),
          heartbeat(b.heartbeat),
          rig(b.rig),
          folder(b.folder),
          signer(auth),
          verifier(auth, "ffrig-tuner", b.heartbeat, bounds),
          reader(*b.rig, bounds, &auth) {}
    RigBus* bus;
    Heartbeat* heartbeat;
    const RigConfig* rig;
    std::string folder;
    Signer signer;
    Verifier verifier;
    TaskFileReader reader;
    Impl* node = nullptr;
    std::size_t index = 0;
    std::map<std::int64_t, std::string> answered;  // task -> checksum of the file answered
    std::map<std::int64_t, ffrig_lcm::theta_update_t> updates;
    std::map<std::int64_t, ffrig_lcm::tuner_refusal_t> refusals;
    std::unique_ptr<LiveTasks> live;  // --live: its bus's tasks assembled from the samples

    void on_live(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
      try {
        heartbeat->count_received();
        const long size = verifier.accept(rb, channel);
        if (size >= 0) live->on_message(channel, rb->data, static_cast<std::size_t>(size));
      } catch (const std::exception& e) {
        heartbeat->count_decode_error();
        fmt::print(stderr, "ffrig-tuner: axis {}: corrupt message on {}: {}\n",
                   node->axis_name(index), channel, e.what());
      }
    }

    void on_task_file(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
      try {
        node->on_task_file(*this, rb, channel);
      } catch (const std::exception& e) {
        heartbeat->count_decode_error();
        fmt::print(stderr, "ffrig-tuner: error handling {}: {}\n", channel, e.what());
      }
    }
  };

  // The axes' data of one task, as they come in.
  struct Pending {
    std::vector<std::optional<TaskData>> axes;
    std::vector<std::string> sources;
  };

  Impl(const LoadedConfig& c, MimoLoopModel m, EstimatorConfig e,
       const std::vector<TunerAxisBus>& buses, const AuthSettings& auth, bool live)
      : config(c), model(std::move(m)), estimator(std::move(e)), scheduler(estimator.method) {
    if (buses.size() != model.axes())
      throw ConfigError(
          fmt::format("{} axis buses for a {}-axis stage", buses.size(), model.axes()));
    const int capacity = static_cast<int>(config.process.lcm.queue_capacity);
    for (const TunerAxisBus& b : buses) {
      axes.push_back(std::make_unique<Axis>(b, auth, config.process.lcm.bounds));
      Axis& a = *axes.back();
      a.node = this;
      a.index = axes.size() - 1;
      lcm::LCM& control = a.bus->control();
      watch(control);
      if (!live) {
        control.subscribe(channel::kTaskFile, &Axis::on_task_file, &a)->setQueueCapacity(1000);
        continue;
      }
      // As the one-axis --live: the task channels, the servo blocks from their own port and
      // from the URL too (where lcm-logplayer replays a task file).
      a.live = std::make_unique<LiveTasks>(*b.rig, config.process, *b.heartbeat,
                                           "ffrig-tuner: axis " + axis_name(a.index) + ": live");
      for (const char* ch :
           {channel::kTaskStart, channel::kServo, channel::kServoBlock, channel::kTaskEnd})
        control.subscribe(ch, &Axis::on_live, &a)->setQueueCapacity(capacity);
      if (lcm::LCM& servo = a.bus->of(channel::kServoBlock); &servo != &control) {
        servo.subscribe(channel::kServoBlock, &Axis::on_live, &a)->setQueueCapacity(capacity);
        watch(servo);
      }
    }
  }

  void watch(lcm::LCM& lcm) {
    fds.push_back({lcm.getFileno(), POLLIN, 0});
    instances.push_back(&lcm);
  }

  // --live: axis a's task is assembled (or given up): it joins the other axes' of its task.
  void live_outcome(Axis& axis, LiveTasks::Outcome o) {
    if (!o.data) {
      if (o.unpaired) {
        scheduler.reset();
        first.reset();
      }
      refuse(o.task, "live", fmt::format("axis {}: {}", axis_name(axis.index), o.refusal));
      return;
    }
    Pending& p = pending[o.task];
    p.axes.resize(axes.size());
    p.sources.resize(axes.size());
    p.axes[axis.index] = std::move(*o.data);
    p.sources[axis.index] = "live";
    for (const auto& a : p.axes)
      if (!a) return;  // another axis's task is still being assembled
    estimate(o.task);
  }

  std::string axis_name(std::size_t a) const {
    return a < model.axis_names.size() ? model.axis_names[a] : std::to_string(a);
  }

  void on_task_file(Axis& axis, const lcm::ReceiveBuffer* rb, const std::string& channel) {
    axis.heartbeat->count_received();
    const long size = axis.verifier.accept(rb, channel);
    if (size < 0) return;
    ffrig_lcm::task_file_t m{};
    std::string why;
    if (!decode_bounded(m, rb->data, static_cast<std::size_t>(size), config.process.lcm.bounds,
                        channel::kTaskFile, why)) {
      axis.heartbeat->count_decode_error();
      fmt::print(stderr, "ffrig-tuner: axis {}: {}\n", axis_name(axis.index), why);
      return;
    }
    if (const auto k = axis.answered.find(m.task); k != axis.answered.end()) {
      if (k->second != m.checksum) return;  // another file for an answered task: not used
      answer_again(axis, m.task);
      return;
    }
    axis.answered[m.task] = m.checksum;
    Pending& p = pending[m.task];
    p.axes.resize(axes.size());
    p.sources.resize(axes.size());
    try {
      if (m.failed)
        throw LogFileError(
            fmt::format("{}: the logger could not write it whole ({})", m.path, m.problem));
      const auto& tc = config.process.tuner;
      const TaskData& task = axis.reader.read(
          axis.folder, m.path,
          {tc.max_file_bytes, tc.read_timeout, [] { return shutdown_requested(); }},
          tc.verify_checksum ? &m.checksum : nullptr);
      if (task.task != m.task)
        throw LogFileError(fmt::format("{}: it holds task {}, announced as task {}; not used",
                                       m.path, task.task, m.task));
      p.axes[axis.index] = task;
      p.sources[axis.index] = m.path;
    } catch (const Error& e) {
      refuse(m.task, m.path, fmt::format("axis {}: {}", axis_name(axis.index), e.what()));
      return;
    }
    for (const auto& a : p.axes)
      if (!a) return;  // another axis's file of this task is still to come
    estimate(m.task);
  }

  // Every axis's file of `task` is in: the stacked task, the update due (m2 pairs), the rows.
  void estimate(std::int64_t task) {
    Pending p = std::move(pending[task]);
    pending.erase(task);
    for (auto& h : axes) h->heartbeat->set_state(state::kEstimating);
    std::vector<const TaskData*> of;
    for (const auto& t : p.axes) of.push_back(&*t);
    MimoTaskData data;
    try {
      data = stack_axis_tasks(model, task, of, p.sources);
    } catch (const Error& e) {
      refuse(task, p.sources[0], e.what());
      return;
    }
    try {
      const auto due = scheduler.task_finished(task, data.theta);
      if (!due) {
        first = std::move(data);
        fmt::print(stderr, "ffrig-tuner: task {} held as the first of an m2 pair\n", task);
      } else {
        const bool pair = due->second >= 0;
        const MimoUpdate u = pair ? estimate_mimo_update(model, estimator, *first, &data)
                                  : estimate_mimo_update(model, estimator, data);
        publish(u.update, p.sources);
      }
    } catch (const Error& e) {
      scheduler.reset();
      refuse(task, p.sources[0],
             fmt::format("task {}: estimator: {}; no update computed", task, e.what()));
    }
    for (auto& h : axes) h->heartbeat->set_state(h->live ? state::kListening : state::kWatching);
  }

  void publish(const Update& stacked, const std::vector<std::string>& sources) {
    const std::int64_t answered = stacked.second_task >= 0 ? stacked.second_task : stacked.task;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      // The whole update on every axis's bus: each controller tests all of it against the stop
      // rule, as ffrig-session does, and applies its row if its guard passes it.
      ffrig_lcm::theta_update_t m = to_message(stacked, sources[a]);
      m.utime = utime_now();
      axes[a]->signer.publish(axes[a]->bus->control(), channel::kTheta, m);
      axes[a]->updates[answered] = m;
    }
    // One JSON line per update on stdout, the stacked theta as ffrig-session prints it.
    std::cout << fmt::format("{{\"task\": {}, \"theta_next\": {}}}", stacked.task,
                             format_theta(stacked.theta_next))
              << std::endl;
  }

  void refuse(std::int64_t task, const std::string& source, const std::string& reason) {
    fmt::print(stderr, "ffrig-tuner: refused: {}\n", reason);
    pending.erase(task);
    const ffrig_lcm::tuner_refusal_t r = refusal_message(task, source, reason);
    for (auto& a : axes) {
      a->heartbeat->set_last_error(reason);
      a->signer.publish(a->bus->control(), channel::kTunerRefusal, r);
      a->refusals[task] = r;
    }
  }

  void answer_again(Axis& axis, std::int64_t task) {
    if (const auto u = axis.updates.find(task); u != axis.updates.end())
      axis.signer.publish(axis.bus->control(), channel::kTheta, u->second);
    if (const auto r = axis.refusals.find(task); r != axis.refusals.end())
      axis.signer.publish(axis.bus->control(), channel::kTunerRefusal, r->second);
  }

  const LoadedConfig& config;
  MimoLoopModel model;
  EstimatorConfig estimator;
  UpdateScheduler scheduler;
  std::vector<std::unique_ptr<Axis>> axes;
  std::vector<pollfd> fds;           // every LCM instance the node reads
  std::vector<lcm::LCM*> instances;  // fds[i]'s
  std::map<std::int64_t, Pending> pending;
  std::optional<MimoTaskData> first;  // m2: the first task of the pair
};

MimoTunerNode::MimoTunerNode(const LoadedConfig& config, MimoLoopModel model,
                             EstimatorConfig estimator, std::vector<TunerAxisBus> axes,
                             const AuthSettings& auth, bool live)
    : impl_(std::make_unique<Impl>(config, std::move(model), std::move(estimator), axes, auth,
                                   live)) {}
MimoTunerNode::~MimoTunerNode() = default;

int MimoTunerNode::run() {
  for (auto& a : impl_->axes)
    a->heartbeat->set_state(a->live ? state::kListening : state::kWatching);
  std::vector<pollfd>& fds = impl_->fds;
  while (!shutdown_requested()) {
    timespec ts{0, 50'000'000};
    const int rc = ppoll(fds.data(), fds.size(), &ts, nullptr);
    if (rc < 0 && errno != EINTR) return 3;
    for (std::size_t i = 0; i < fds.size() && rc > 0; ++i)
      if ((fds[i].revents & POLLIN) != 0 && impl_->instances[i]->handle() != 0) return 3;
    for (auto& a : impl_->axes)
      if (a->live)
        while (auto o = a->live->next()) impl_->live_outcome(*a, std::move(*o));
  }
  return 0;
}

}  // namespace ffrig::rig
