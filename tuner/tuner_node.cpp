// ffrig-tuner: estimates theta^{j+1} with any instrument of the core library.
//   --log FILE [--log FILE2]  offline: prints the update as JSON and exits 0, or names the
//                             problem and exits 1 (m2 takes the two files of a task pair)
//   --watch                   reads each task file the logger announces on FFRIG_TASK_FILE and
//                             broadcasts theta on FFRIG_THETA (the rig's normal loop)
//   --live                    assembles tasks from FFRIG_TASK_START / FFRIG_SERVO /
//                             FFRIG_TASK_END on the bus (e.g. replayed by lcm-logplayer)
// A task that cannot be used (missing or duplicate samples, cut off, marked unusable, bad file,
// estimator error) is refused on FFRIG_TUNER_REFUSAL with the reason; no theta is broadcast.
#include "tuner_node.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "ffrig/batched_estimator.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/confined_file.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "ffrig/rig/task_file_reader.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/session.hpp"
#include "live_tasks.hpp"

namespace ffrig::rig {
namespace {

// Tasks in, updates out: the same pairing rule as the in-process engine (UpdateScheduler). The
// rig's loop (--watch, --live) estimates with the engine's estimator (fastpath's, bit for bit
// core's estimate_update), keeping the signals that depend only on the reference and the model
// from task to task in `cache_`; --log with core's reference, so that tuner_log_live_watch_agree
// holds the one to the other on real task files.
class Estimation {
 public:
  explicit Estimation(const RigConfig& config)
      : config_(config), model_(loop_model(config)), scheduler_(config.estimator.method) {}

  /// The update due after `task`, or nullopt (m2: first of a pair). @throws ffrig::Error
  /// (The first of an m2 pair is copied into buffers kept from pair to pair.)
  std::optional<Update> add(const TaskData& task) {
    const auto due = scheduler_.task_finished(task.task, task.theta);
    if (!due) {
      pending_ = task;
      has_pending_ = true;
      return std::nullopt;
    }
    if (due->second >= 0) {
      if (!has_pending_ || pending_.task != due->first)
        throw ProtocolError("m2: the first task of the pair is not at hand");
      has_pending_ = false;
      return estimate(pending_, &task);
    }
    return estimate(task, nullptr);
  }
  /// --log: core's reference estimator from now on.
  void use_reference() { reference_ = true; }
  /// One update of a task of the config's own loop, simulated (when the config has a true
  /// plant) and dropped: the first task from the rig then finds the reference's signals in
  /// `cache_` and the estimator's memory touched, as every later task does (without it, its
  /// update took ~3 ms longer). Nothing is kept but the cache.
  void warm_up() {
    if (!model_.true_plant) return;
    try {
      FeedbackFeedforwardController c(config_.feedback, config_.basis, reference_signal(config_));
      PlantEmulator p(*model_.true_plant, config_.noise, config_.feedback, config_.seed,
                      extended_plant(config_));
      TaskData first, second;
      run_task(c, p, config_.theta0, 0, 0, first);
      const bool pair = tasks_per_update(config_.estimator.method) == 2;
      if (pair) run_task(c, p, config_.theta0, 1, 0, second);
      estimate(first, pair ? &second : nullptr);
    } catch (const std::exception&) {
      // Only a warm-up: a config whose simulated task cannot be estimated is the real tasks'
      // to refuse, by name.
    }
  }
  void reset() {
    scheduler_.reset();
    has_pending_ = false;
  }
  const RigConfig& config() const { return config_; }

 private:
  Update estimate(const TaskData& task, const TaskData* second) {
    return reference_ ? estimate_update(model_, config_.estimator, task, second)
                      : estimate_update_fast(model_, config_.estimator, task, second, cache_);
  }

  const RigConfig& config_;
  LoopModel model_;
  UpdateScheduler scheduler_;
  EstimatorCache cache_;
  bool reference_ = false;
  TaskData pending_;
  bool has_pending_ = false;
};

class TunerNodeImpl {
 public:
  /// `folder`: --watch reads task files only inside it (confinement_folder of [logger] dir).
  /// `own_bus`: the one-instance constructor's bus (`bus` is then nullptr).
  TunerNodeImpl(const LoadedConfig& config, std::unique_ptr<RigBus> own_bus, RigBus* bus,
                Heartbeat& heartbeat, bool live, bool once, const AuthSettings& auth,
                std::string folder = "")
      : config_(config),
        own_bus_(std::move(own_bus)),
        bus_(bus ? *bus : *own_bus_),
        lcm_(bus_.control()),
        heartbeat_(heartbeat),
        auth_(auth),
        signer_(auth),
        verifier_(auth, "ffrig-tuner", &heartbeat, config.process.lcm.bounds),
        estimation_(config.rig),
        reader_(config.rig, config.process.lcm.bounds, &auth_),
        once_(once),
        folder_(std::move(folder)) {
    const int capacity = static_cast<int>(config.process.lcm.queue_capacity);
    if (live) {
      live_ =
          std::make_unique<LiveTasks>(config.rig, config.process, heartbeat, "ffrig-tuner: live");
      lcm_.subscribe(channel::kTaskStart, &TunerNodeImpl::on_live, this)
          ->setQueueCapacity(capacity);
      // The servo blocks from their port, and from the URL too (lcm-logplayer replays a task
      // file there), where a file of single samples (ffrig-import's) replays FFRIG_SERVO.
      lcm_.subscribe(channel::kServo, &TunerNodeImpl::on_live, this)->setQueueCapacity(capacity);
      lcm_.subscribe(channel::kServoBlock, &TunerNodeImpl::on_live, this)
          ->setQueueCapacity(capacity);
      if (lcm::LCM& servo = bus_.of(channel::kServoBlock); &servo != &lcm_)
        servo.subscribe(channel::kServoBlock, &TunerNodeImpl::on_live, this)
            ->setQueueCapacity(capacity);
      lcm_.subscribe(channel::kTaskEnd, &TunerNodeImpl::on_live, this)->setQueueCapacity(capacity);
    } else {
      lcm_.subscribe(channel::kTaskFile, &TunerNodeImpl::on_task_file, this)
          ->setQueueCapacity(capacity);
    }
  }

  /// Runs until a signal (or, with --once, the first update or refusal). Returns the exit code:
  /// a daemon stopped by SIGINT/SIGTERM exits 0 whatever it refused (refusals are reported on
  /// FFRIG_TUNER_REFUSAL); only --once reports its one outcome (0 update, 1 refusal).
  int run() {
    while (!shutdown_requested()) {
      bus_.handle_within(50'000'000);
      while (!files_.empty() && !shutdown_requested()) {
        const auto a = std::move(files_.front());
        files_.pop_front();
        from_file(a);
      }
      if (live_)
        while (auto o = live_->next()) finish_live(std::move(*o));
      if (once_ && outcomes_ > 0) break;
    }
    // --once answers with its one outcome; a watching tuner told to stop stopped cleanly.
    return once_ ? last_exit_ : 0;
  }

  void warm_up() { estimation_.warm_up(); }

  void on_task_file(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
    try {
      heartbeat_.count_received();
      const long payload = verifier_.accept(rb, channel);
      if (payload < 0) return;
      ffrig_lcm::task_file_t a{};
      std::string why;
      if (!decode_bounded(a, rb->data, static_cast<std::size_t>(payload), bounds(),
                          channel::kTaskFile, why)) {
        heartbeat_.count_decode_error();
        fmt::print(stderr, "ffrig-tuner: {}; ignored\n", why);
        return;
      }
      files_.push_back(std::move(a));
    } catch (const std::exception& e) {
      heartbeat_.count_decode_error();
      fmt::print(stderr, "ffrig-tuner: corrupt message on {}: {}\n", channel, e.what());
    }
  }

  void on_live(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
    try {
      heartbeat_.count_received();
      const long payload = verifier_.accept(rb, channel);
      if (payload < 0) return;
      live_->on_message(channel, rb->data, static_cast<std::size_t>(payload));
    } catch (const std::exception& e) {
      heartbeat_.count_decode_error();
      fmt::print(stderr, "ffrig-tuner: corrupt message on {}: {}\n", channel, e.what());
    }
  }

  /// Offline: files -> one update printed as JSON.
  int offline(const std::vector<std::string>& paths) {
    std::optional<Update> update;
    estimation_.use_reference();
    std::vector<std::pair<std::int64_t, Eigen::VectorXd>> read;  // task, theta: for m2's words
    try {
      for (const auto& p : paths) {
        const TaskData task = read_task_file(p, config_.rig, bounds(), &auth_);
        read.emplace_back(task.task, task.theta);
        update = estimation_.add(task);
      }
    } catch (const Error& e) {
      fmt::print(stderr, "ffrig-tuner: {}\n", e.what());
      return 1;
    }
    if (!update) {
      // m2 pairs two tasks run with the same theta (UpdateScheduler): say which rule the files
      // broke, not only that a pair is wanted.
      if (read.size() < 2)
        fmt::print(stderr,
                   "ffrig-tuner: method m2 needs two task files run with the same theta (--log A "
                   "--log B); {} given\n",
                   read.size());
      else
        fmt::print(stderr,
                   "ffrig-tuner: task {} ({}) ran theta = {} and task {} ({}) ran theta = {}: m2 "
                   "needs two tasks run with the same theta (a session with --method m2 runs "
                   "them in pairs)\n",
                   read[read.size() - 2].first, paths[read.size() - 2],
                   format_theta(read[read.size() - 2].second), read.back().first, paths.back(),
                   format_theta(read.back().second));
      return 1;
    }
    emit_update(update_json(*update, config_.rig.basis.names(), paths.back()));
    return 0;
  }

 private:
  const MessageBounds& bounds() const { return config_.process.lcm.bounds; }

  /// A task file announced again (the controller asked again because no theta reached it):
  /// the answer given is sent again; the task is not estimated twice. True if it was known.
  bool answer_again(const ffrig_lcm::task_file_t& a) {
    const auto k = answered_.find(a.task);
    if (k == answered_.end() || k->second.first != a.checksum) return false;
    if (const auto u = updates_.find(a.task); u != updates_.end())
      signer_.publish(lcm_, channel::kTheta, u->second);
    if (const auto r = refusals_.find(a.task); r != refusals_.end())
      signer_.publish(lcm_, channel::kTunerRefusal, r->second);
    fmt::print(stderr, "ffrig-tuner: task {} announced again: its answer sent again\n", a.task);
    return true;
  }

  void from_file(const ffrig_lcm::task_file_t& a) {
    if (answer_again(a)) return;
    answered_[a.task] = {a.checksum, true};
    heartbeat_.set_task(a.task);
    heartbeat_.set_state(state::kEstimating);
    try {
      if (a.failed)
        throw LogFileError(
            fmt::format("{}: the logger could not write it whole ({})", a.path, a.problem));
      // Only a regular file inside the session folder, read once, streamed through the
      // reader's buffers (task_file_reader.hpp); the refusal never tells anything about the
      // file's bytes (no hash: that would make the tuner a hash oracle).
      const auto& tc = config_.process.tuner;
      const TaskData& task =
          reader_.read(folder_, a.path,
                       {tc.max_file_bytes, tc.read_timeout, [] { return shutdown_requested(); }},
                       tc.verify_checksum ? &a.checksum : nullptr);
      check_announced_task(a, task);
      handle(task, a.path);
    } catch (const TaskRefused& e) {
      estimation_.reset();
      refuse(e.task(), a.path, e.what());
    } catch (const Error& e) {
      estimation_.reset();
      refuse(a.task, a.path, e.what());
    }
    heartbeat_.set_state(state::kWatching);
  }

  /// A file that holds another task than its announcement names is not that task's data (a
  /// mix-up or a replay): refused, naming both, so no theta is sent for the announced task.
  static void check_announced_task(const ffrig_lcm::task_file_t& a, const TaskData& task) {
    if (task.task != a.task)
      throw LogFileError(fmt::format("{}: it holds task {}, announced as task {}; not used", a.path,
                                     task.task, a.task));
  }

  /// A live task's outcome (live_tasks.hpp): its update, or its refusal.
  void finish_live(LiveTasks::Outcome o) {
    if (!o.data) {
      if (o.unpaired) estimation_.reset();
      refuse(o.task, "live", o.refusal);
      return;
    }
    try {
      handle(*o.data, "live");
    } catch (const TaskRefused& e) {
      estimation_.reset();
      refuse(e.task(), "live", e.what());
    } catch (const Error& e) {
      estimation_.reset();
      refuse(o.task, "live", e.what());
    }
  }

  void handle(const TaskData& task, const std::string& source) {
    const std::int64_t id = task.task;
    std::optional<Update> update;
    try {
      update = estimation_.add(task);
    } catch (const Error& e) {
      throw TaskRefused(
          id, fmt::format("{}: task {}: estimator: {}; no update computed", source, id, e.what()));
    }
    if (!update) {
      fmt::print(stderr, "ffrig-tuner: task {} held as the first of an m2 pair\n", id);
      return;
    }
    ffrig_lcm::theta_update_t m = to_message(*update, source);
    m.utime = utime_now();
    signer_.publish(lcm_, channel::kTheta, m);
    updates_[m.second_task >= 0 ? m.second_task : m.task] = m;
    emit_update(update_json(*update, config_.rig.basis.names(), source));
    // The estimator's warnings (bootstrap, model-set tests) on the console, not only in JSON.
    for (const std::string& w : update->warnings)
      fmt::print(stderr, "ffrig-tuner: task {}: warning: {}\n", id, w);
    ++outcomes_;
    last_exit_ = 0;
  }

  void refuse(std::int64_t task, const std::string& source, const std::string& reason) {
    fmt::print(stderr, "ffrig-tuner: refused: {}\n", reason);
    heartbeat_.set_last_error(reason);
    const ffrig_lcm::tuner_refusal_t r = refusal_message(task, source, reason);
    signer_.publish(lcm_, channel::kTunerRefusal, r);
    refusals_[task] = r;
    ++outcomes_;
    last_exit_ = 1;
  }

  const LoadedConfig& config_;
  std::unique_ptr<RigBus> own_bus_;
  RigBus& bus_;
  lcm::LCM& lcm_;  // the control bus
  Heartbeat& heartbeat_;
  AuthSettings auth_;
  Signer signer_;
  Verifier verifier_;
  Estimation estimation_;
  TaskFileReader reader_;  // --watch: its buffers serve every task file
  bool once_;
  std::string folder_;
  std::deque<ffrig_lcm::task_file_t> files_;
  // --watch: the answer to each task file (by task id), sent again when it is announced again.
  std::map<std::int64_t, std::pair<std::string, bool>> answered_;  // checksum
  std::map<std::int64_t, ffrig_lcm::theta_update_t> updates_;
  std::map<std::int64_t, ffrig_lcm::tuner_refusal_t> refusals_;
  std::unique_ptr<LiveTasks> live_;  // --live only
  int outcomes_ = 0;
  int last_exit_ = 0;

 public:
  /// --json-out: every update also goes to this stream, one JSON object per line.
  std::ostream* json_out_ = nullptr;

 private:
  void emit_update(const nlohmann::json& update) {
    const std::string line = update.dump();
    std::cout << line << std::endl;
    if (json_out_) *json_out_ << line << std::endl;
  }
};

}  // namespace

struct TunerNode::Impl : TunerNodeImpl {
  using TunerNodeImpl::TunerNodeImpl;
};

TunerNode::TunerNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat, bool live,
                     bool once, const AuthSettings& auth, std::string folder)
    : impl_(std::make_unique<Impl>(config, std::make_unique<RigBus>(lcm, ""), nullptr, heartbeat,
                                   live, once, auth, std::move(folder))) {}
TunerNode::TunerNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat, bool live,
                     bool once, const AuthSettings& auth, std::string folder)
    : impl_(std::make_unique<Impl>(config, nullptr, &bus, heartbeat, live, once, auth,
                                   std::move(folder))) {}
TunerNode::~TunerNode() = default;
void TunerNode::warm_up() { impl_->warm_up(); }
int TunerNode::run() { return impl_->run(); }
int TunerNode::offline(const std::vector<std::string>& paths) { return impl_->offline(paths); }
void TunerNode::also_write_updates_to(std::ostream* out) { impl_->json_out_ = out; }

}  // namespace ffrig::rig
