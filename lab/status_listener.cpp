// ffrig-status's listener (status_listener.hpp): what it heard of each process, channel and task.
#include "status_listener.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/records/task_end_json.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/rig/theta_text.hpp"

namespace ffrig::rig {
namespace {

using nlohmann::json;

constexpr const char* kProcessOrder[] = {"plant", "controller", "logger", "tuner"};

/// A message decoded as T; nullopt if it does not decode (counted by the caller).
template <class T>
std::optional<T> decode(const lcm::ReceiveBuffer* rb) {
  T m;
  if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return std::nullopt;
  return m;
}

/// Everything the bus said about one task.
struct TaskRecord {
  std::int64_t task = -1;
  std::vector<double> theta;
  std::int64_t samples = 0, servo_seen = 0;
  double max_abs_e = 0.0;
  std::optional<ffrig_lcm::task_end_t> end;
  std::optional<ffrig_lcm::theta_update_t> update;
  std::optional<ffrig_lcm::theta_decision_t> decision;
  std::optional<std::string> refusal;
  std::string file;  ///< the logger's task file, once announced
  bool printed = false;
};

struct ProcessRecord {
  ffrig_lcm::heartbeat_t first, last;
  std::int64_t beats = 0;
  std::int64_t last_seen_ns = 0;
};

class ListenerImpl {
 public:
  ListenerImpl(lcm::LCM& lcm, const RigConfig& config, bool follow, bool as_json,
               std::int64_t queue_capacity, const AuthSettings& auth, lcm::LCM* servo,
               const MessageBounds& bounds)
      : config_(config),
        follow_(follow),
        json_(as_json),
        auth_(auth),
        verifier_(auth, "ffrig-status", nullptr, bounds) {
    // Following a session needs no plant traffic (3 of every 4 messages): fewer to keep up with.
    lcm::Subscription* s = lcm.subscribe(
        follow ? "FFRIG_(SERVO|SERVO_BLK|TASK_.*|THETA.*|TUNER_REFUSAL|HEARTBEAT_.*)" : "FFRIG_.*",
        &ListenerImpl::on_message, this);
    s->setQueueCapacity(static_cast<int>(queue_capacity));
    if (follow && servo && servo != &lcm)
      servo->subscribe(channel::kServoBlock, &ListenerImpl::on_message, this)
          ->setQueueCapacity(static_cast<int>(queue_capacity));
  }

  bool session_over() const { return session_over_ns_ > 0; }
  /// The session ended, and not because the controller failed to start it.
  bool session_ran() const {
    return session_over() && session_code_ != ffrig_lcm::heartbeat_t::FAILED;
  }
  std::int64_t session_over_ns() const { return session_over_ns_; }

  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
    if (verifier_.accept(rb, channel) < 0) return;  // counted, named on stderr, shown in status
    try {
      dispatch(rb, channel);
    } catch (const std::exception& e) {
      fmt::print(stderr, "ffrig-status: message on {}: {}\n", channel, e.what());
    }
  }

  /// --follow: prints every task whose line is complete; `all` prints the rest too.
  void flush(bool all) {
    for (auto& [id, t] : tasks_) {
      if (t.printed) continue;
      const bool next_started = tasks_.count(id + 1) > 0;
      const bool m2_first = t.end && next_started && method_ == "m2" && !t.decision &&
                            (!t.file.empty() || tasks_[id + 1].decision);
      if (all || t.decision || m2_first) print_task(t);
    }
  }

  void print_status(double listened_s, const std::string& url) const {
    json procs = json::object();
    for (const auto& [name, p] : processes_) {
      const double dt = static_cast<double>(p.last.utime - p.first.utime) * 1e-6;
      const double rate =
          dt > 0 ? static_cast<double>(p.last.received - p.first.received) / dt : NAN;
      procs[name] = {{"pid", p.last.pid},
                     {"state", p.last.state},
                     {"state_code", p.last.state_code},  // heartbeat_t's constants
                     {"task", p.last.task},
                     {"seq", p.last.seq},
                     {"beats", p.beats},
                     {"received", p.last.received},
                     {"received_per_s", std::isfinite(rate) ? json(rate) : json(nullptr)},
                     {"decode_errors", p.last.decode_errors},
                     {"lost", p.last.lost},
                     {"last_error", p.last.last_error},
                     {"age_s", static_cast<double>(monotonic_ns() - p.last_seen_ns) * 1e-9}};
    }
    json channels = json::object();
    for (const auto& [name, n] : channel_counts_)
      channels[name] = {{"messages", n}, {"per_s", static_cast<double>(n) / listened_s}};
    json out = {{"url", url},
                {"listened_s", listened_s},
                {"processes", procs},
                {"channels", channels},
                {"undecodable", undecodable_},
                {"refused", verifier_.refused()},
                {"last_refusal", verifier_.last_refusal()},
                {"finished", finished_}};
    if (!theta_.empty()) out["theta"] = theta_;
    if (last_end_) {  // as controller.json and session.json spell a task end
      json end = records::task_end_json(*last_end_);
      end["task"] = last_end_->task;
      end["theta"] = last_end_->theta;
      out["last_task_end"] = std::move(end);
    }
    if (last_decision_)
      out["last_decision"] = {{"task", last_decision_->task},
                              {"for_task", last_decision_->for_task},
                              {"accepted", last_decision_->accepted != 0},
                              {"reason", last_decision_->reason},
                              {"theta", last_decision_->theta}};
    if (json_) {
      fmt::print("{}\n", out.dump());
      return;
    }
    fmt::print("bus {}, listened {:.1f} s\n", url, listened_s);
    fmt::print("{:<11} {:>7} {:<24} {:>5} {:>6} {:>10} {:>6} {:>6}  {}\n", "process", "pid",
               "state", "task", "age s", "recv/s", "lost", "decerr", "last error");
    for (const char* name : kProcessOrder) {
      auto it = processes_.find(name);
      if (it == processes_.end()) {
        const auto f = finished_.find(name);
        fmt::print("{:<11} {:>7} {}\n", name, "-",
                   f != finished_.end() ? "finished: " + f->second
                                        : std::string("no heartbeat (not running?)"));
        continue;
      }
      const json& p = procs[name];
      fmt::print(
          "{:<11} {:>7} {:<24} {:>5} {:>6.1f} {:>10} {:>6} {:>6}  {}\n", name, p["pid"].get<int>(),
          p["state"].get<std::string>(), p["task"].get<std::int64_t>(), p["age_s"].get<double>(),
          p["received_per_s"].is_null() ? std::string("-")
                                        : fmt::format("{:.0f}", p["received_per_s"].get<double>()),
          p["lost"].get<std::int64_t>(), p["decode_errors"].get<std::int64_t>(),
          p["last_error"].get<std::string>());
    }
    if (!channel_counts_.empty()) {
      std::vector<std::string> parts;
      for (const auto& [name, n] : channel_counts_)
        parts.push_back(fmt::format("{} {:.0f}/s", name, static_cast<double>(n) / listened_s));
      fmt::print("channels: {}\n", fmt::join(parts, ", "));
    }
    if (verifier_.refused() > 0)
      fmt::print("refused by authentication: {} messages; last {}\n", verifier_.refused(),
                 verifier_.last_refusal());
    if (!theta_.empty()) fmt::print("theta in use: {}\n", theta_text(theta_));
    if (last_end_)
      fmt::print(
          "last task end: task {} {} rms(e) {:.3e} m, overruns {}, resends {}, stale y {}, u->y "
          "p99 {:.0f} us{}\n",
          last_end_->task,
          last_end_->status == ffrig_lcm::task_end_t::STATUS_COMPLETE ? "complete" : "STOPPED",
          last_end_->error_rms, last_end_->overruns, last_end_->resends, last_end_->stale_y,
          last_end_->latency_p99_us, last_end_->usable ? "" : ", unusable: " + last_end_->reason);
    if (last_decision_)
      fmt::print("last decision: for task {}: {}{}\n", last_decision_->for_task,
                 last_decision_->accepted ? "applied" : "kept theta",
                 last_decision_->reason.empty() ? "" : " (" + last_decision_->reason + ")");
  }

  void mark_finished(const std::string& process, const std::string& what) {
    finished_[process] = what;
  }

  int missing_processes() const {
    int n = 0;
    for (const char* name : kProcessOrder)
      n += processes_.count(name) == 0 && finished_.count(name) == 0 ? 1 : 0;
    return n;
  }

 private:
  TaskRecord& task(std::int64_t id) {
    TaskRecord& t = tasks_[id];
    t.task = id;
    return t;
  }

  void dispatch(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    ++channel_counts_[channel];
    auto servo_seen = [&](const ffrig_lcm::servo_sample_t& s) {
      TaskRecord& t = task(s.task);
      ++t.servo_seen;
      t.max_abs_e = std::max(t.max_abs_e, std::abs(s.e));
    };
    if (channel == channel::kServoBlock) {
      if (!follow_) return;
      const auto b = decode<ffrig_lcm::servo_block_t>(rb);  // fixed size: nothing allocated
      if (!b || b->n < 1 || b->n > ffrig_lcm::servo_block_t::CAPACITY) return bad(channel);
      for (std::int32_t i = 0; i < b->n; ++i) servo_seen(b->samples[i]);
    } else if (channel == channel::kServo) {  // a replayed file of single samples
      if (!follow_) return;
      const auto s = decode<ffrig_lcm::servo_sample_t>(rb);
      if (!s) return bad(channel);
      servo_seen(*s);
    } else if (channel == channel::kTaskStart) {
      const auto m = decode<ffrig_lcm::task_start_t>(rb);
      if (!m) return bad(channel);
      theta_ = m->theta;
      method_ = m->method;
      TaskRecord& t = task(m->task);
      t.theta = m->theta;
      t.samples = m->samples;
    } else if (channel == channel::kTaskEnd) {
      const auto m = decode<ffrig_lcm::task_end_t>(rb);
      if (!m) return bad(channel);
      last_end_ = *m;
      TaskRecord& t = task(m->task);
      if (t.theta.empty()) t.theta = m->theta;
      t.end = *m;
    } else if (channel == channel::kTheta) {
      const auto m = decode<ffrig_lcm::theta_update_t>(rb);
      if (!m) return bad(channel);
      task(m->second_task >= 0 ? m->second_task : m->task).update = *m;
    } else if (channel == channel::kThetaDecision) {
      const auto m = decode<ffrig_lcm::theta_decision_t>(rb);
      if (!m) return bad(channel);
      last_decision_ = *m;
      theta_ = m->theta;
      task(m->for_task).decision = *m;
    } else if (channel == channel::kTunerRefusal) {
      const auto m = decode<ffrig_lcm::tuner_refusal_t>(rb);
      if (!m) return bad(channel);
      task(m->task).refusal = m->reason;
    } else if (channel == channel::kTaskFile) {
      const auto m = decode<ffrig_lcm::task_file_t>(rb);
      if (!m) return bad(channel);
      task(m->task).file = m->path;
    } else if (channel.rfind(channel::kHeartbeatPrefix, 0) == 0) {
      const auto m = decode<ffrig_lcm::heartbeat_t>(rb);
      if (!m) return bad(channel);
      std::string name = m->process;
      if (name.rfind("ffrig-", 0) == 0) name = name.substr(6);
      ProcessRecord& p = processes_[name];
      if (p.beats++ == 0) p.first = *m;
      p.last = *m;
      p.last_seen_ns = monotonic_ns();
      // The controller's state code says when the session is over (never its text).
      using H = ffrig_lcm::heartbeat_t;
      const bool over = m->state_code == H::SESSION_DONE || m->state_code == H::SESSION_STOPPED ||
                        m->state_code == H::FAILED;
      if (name == "controller" && over) {
        if (session_over_ns_ == 0) session_over_ns_ = monotonic_ns();
        session_code_ = m->state_code;
      }
    }
    if (follow_) flush(false);
  }

  void bad(const std::string& channel) {
    ++undecodable_;
    fmt::print(stderr, "ffrig-status: a message on {} does not decode as its type\n", channel);
  }

  void print_task(TaskRecord& t) {
    t.printed = true;
    // The logged task is the record (the bus may drop a sample on the way to this listener).
    std::string source = "bus";
    if (!t.file.empty()) {
      try {
        const TaskData data = read_task_file(t.file, config_, MessageBounds{}, &auth_);
        t.max_abs_e = 0.0;
        for (double e : data.e) t.max_abs_e = std::max(t.max_abs_e, std::abs(e));
        t.servo_seen = static_cast<std::int64_t>(data.samples());
        source = "log";
      } catch (const std::exception& e) {
        fmt::print(stderr, "ffrig-status: {}: {}\n", t.file, e.what());
      }
    }
    json j = {{"task", t.task},       {"theta", t.theta},         {"servo_seen", t.servo_seen},
              {"samples", t.samples}, {"max_abs_e", t.max_abs_e}, {"max_abs_e_from", source},
              {"file", t.file}};
    std::string what;
    if (t.end) {
      j["rms_e"] = t.end->error_rms;
      j["status"] = t.end->status;
      j["usable"] = t.end->usable != 0;
      j["overruns"] = t.end->overruns;
    }
    if (t.update) {
      j["theta_next"] = t.update->theta_next;
      j["ci95_low"] = t.update->ci95_low;
      j["ci95_high"] = t.update->ci95_high;
      j["method"] = t.update->method;
      j["warnings"] = t.update->warnings;
    }
    if (t.refusal) j["refusal"] = *t.refusal;
    if (t.decision) {
      j["accepted"] = t.decision->accepted != 0;
      j["reason"] = t.decision->reason;
      what = t.decision->accepted ? "applied" : "kept theta: " + t.decision->reason;
    } else if (method_ == "m2" && t.end && !t.update) {
      what = "first task of an m2 pair: the update comes after the next task";
    } else if (t.refusal) {
      what = "no update: the tuner refused the task: " + *t.refusal;
    } else {
      what = "no decision seen";
    }
    j["controller"] = what;
    if (json_) {
      fmt::print("{}\n", j.dump());
    } else {
      std::string line = fmt::format("task {:>3}  theta {}", t.task, theta_text(t.theta));
      if (t.end)
        line += fmt::format("  rms(e) {:.3e} m  max|e| {:.3e} m", t.end->error_rms, t.max_abs_e);
      if (t.samples > 0 && t.servo_seen != t.samples)
        line += fmt::format(" ({} of {} servo samples {})", t.servo_seen, t.samples,
                            source == "log" ? "logged" : "seen on the bus");
      if (t.update)
        line += fmt::format("  ->  {} {} (95%)", t.update->method, theta_interval_text(*t.update));
      fmt::print("{}  {}\n", line, what);
      // The update's warnings under its line, so that none stays in tuner.out alone (issue 17).
      if (t.update)
        for (const std::string& w : t.update->warnings) fmt::print("          warning: {}\n", w);
    }
    std::fflush(stdout);
  }

  const RigConfig& config_;
  bool follow_, json_;
  std::map<std::string, ProcessRecord> processes_;
  // Processes known to have done their work and exited (mark_finished), with what they did.
  std::map<std::string, std::string> finished_;
  std::map<std::string, std::int64_t> channel_counts_;
  std::map<std::int64_t, TaskRecord> tasks_;
  std::vector<double> theta_;
  std::string method_;
  std::optional<ffrig_lcm::task_end_t> last_end_;
  std::optional<ffrig_lcm::theta_decision_t> last_decision_;
  std::int64_t undecodable_ = 0;
  AuthSettings auth_;
  Verifier verifier_;
  std::int64_t session_over_ns_ = 0;
  std::int8_t session_code_ = ffrig_lcm::heartbeat_t::STARTING;
};

}  // namespace

struct StatusListener::Impl : ListenerImpl {
  using ListenerImpl::ListenerImpl;
};

StatusListener::StatusListener(lcm::LCM& lcm, const RigConfig& config, bool follow, bool as_json,
                               std::int64_t queue_capacity, const AuthSettings& auth,
                               lcm::LCM* servo, const MessageBounds& bounds)
    : impl_(std::make_unique<Impl>(lcm, config, follow, as_json, queue_capacity, auth, servo,
                                   bounds)) {}
StatusListener::~StatusListener() = default;
bool StatusListener::session_over() const { return impl_->session_over(); }
bool StatusListener::session_ran() const { return impl_->session_ran(); }
std::int64_t StatusListener::session_over_ns() const { return impl_->session_over_ns(); }
void StatusListener::flush(bool all) { impl_->flush(all); }
void StatusListener::print_status(double listened_s, const std::string& url) const {
  impl_->print_status(listened_s, url);
}
int StatusListener::missing_processes() const { return impl_->missing_processes(); }
void StatusListener::mark_finished(const std::string& process, const std::string& what) {
  impl_->mark_finished(process, what);
}

}  // namespace ffrig::rig
