// What ffrig-view's page shows (view_model.hpp).
#include "view_model.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

#include "ffrig/enum_names.hpp"
#include "ffrig/rig/theta_text.hpp"

namespace ffrig::view {
namespace {

using nlohmann::json;

/// A text from the bus, cut to kMaxTextBytes (a reason or a state is a line, not a file).
std::string clip(const std::string& s) {
  return s.size() <= ViewLimits::kMaxTextBytes ? s : s.substr(0, ViewLimits::kMaxTextBytes) + "...";
}

/// A number for the page: JSON has no NaN or infinity (null instead).
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json numbers(const std::vector<double>& v) {
  json out = json::array();
  for (double x : v) out.push_back(number(x));
  return out;
}

// The console's formats (ffrig-status --follow): the same digits on the page.
using rig::theta_interval_text;
using rig::theta_text;

/// An envelope's bins as the page's plot series; floats (9 digits) keep the JSON small.
json envelope_json(const Envelope& env) {
  if (env.task() < 0) return nullptr;
  json t = json::array(), emin = json::array(), emax = json::array(), rmin = json::array(),
       rmax = json::array();
  for (std::size_t b = 0; b < env.bins(); ++b) {
    if (env.empty(b)) continue;
    t.push_back(static_cast<float>(env.bin_time(b)));
    emin.push_back(static_cast<float>(env.e_min(b)));
    emax.push_back(static_cast<float>(env.e_max(b)));
    rmin.push_back(static_cast<float>(env.r_min(b)));
    rmax.push_back(static_cast<float>(env.r_max(b)));
  }
  return {{"task", env.task()},
          {"samples", env.samples()},
          {"seen", env.seen()},
          {"max_abs_e", env.max_abs_e()},
          {"t", t},
          {"e_min", emin},
          {"e_max", emax},
          {"r_min", rmin},
          {"r_max", rmax}};
}

constexpr EnumName<Liveness> kLivenessNames[] = {{Liveness::kAlive, "alive"},
                                                 {Liveness::kLate, "late"},
                                                 {Liveness::kGone, "gone"},
                                                 {Liveness::kFinished, "finished"},
                                                 {Liveness::kStopped, "stopped"}};

}  // namespace

const char* liveness_name(Liveness l) { return name_in(kLivenessNames, l); }

ViewModel::ViewModel(std::vector<double> theta0, double heartbeat_period)
    : theta0_(std::move(theta0)), heartbeat_period_(heartbeat_period) {}

ViewModel::TaskRow& ViewModel::task(std::int64_t id) {
  auto it = tasks_.find(id);
  if (it == tasks_.end()) {
    if (tasks_.size() >= ViewLimits::kMaxTasks) tasks_.erase(tasks_.begin());
    it = tasks_.emplace(id, TaskRow{}).first;
    it->second.task = id;
  }
  return it->second;
}

void ViewModel::event(std::int64_t utime, const char* kind, const std::string& text) {
  if (events_.size() >= ViewLimits::kMaxEvents) events_.pop_front();
  events_.push_back({utime, kind, clip(text)});
  ++events_total_;
  urgent_ = true;
}

void ViewModel::on_task_start(const ffrig_lcm::task_start_t& m) {
  method_ = clip(m.method);
  clock_ = clip(m.clock_mode);
  Ts_ = m.Ts;
  theta_names_.clear();
  for (const std::string& n : m.theta_names) theta_names_.push_back(clip(n));
  TaskRow& t = task(m.task);
  t.theta = m.theta;
  t.samples = m.samples;
  if (running_.task() != m.task) {
    last_ = std::move(running_);
    running_ = Envelope(m.task, m.samples, m.Ts);
  }
  urgent_ = true;
}

void ViewModel::on_servo(const ffrig_lcm::servo_sample_t& s) {
  Envelope* env = s.task == running_.task() ? &running_ : s.task == last_.task() ? &last_ : nullptr;
  if (!env || !env->add(s.k, s.e, s.r)) return;
  auto it = tasks_.find(s.task);
  if (it == tasks_.end()) return;
  ++it->second.servo_seen;
  it->second.max_abs_e = env->max_abs_e();
}

void ViewModel::on_task_end(const ffrig_lcm::task_end_t& m) {
  TaskRow& t = task(m.task);
  if (t.theta.empty()) t.theta = m.theta;
  t.end = m;
  t.end->reason = clip(m.reason);
  urgent_ = true;
}

void ViewModel::on_update(const ffrig_lcm::theta_update_t& m) {
  TaskRow& t = task(m.second_task >= 0 ? m.second_task : m.task);
  t.update = m;
  t.update->warnings.clear();
  for (const std::string& w : m.warnings) {
    t.update->warnings.push_back(clip(w));
    event(m.utime, "warning", fmt::format("task {}: {}", t.task, w));
  }
  urgent_ = true;
}

void ViewModel::on_decision(const ffrig_lcm::theta_decision_t& m) {
  TaskRow& t = task(m.for_task);
  t.decision = m;
  t.decision->reason = clip(m.reason);
  if (!m.accepted)
    event(m.utime, "kept theta", fmt::format("task {}: kept theta: {}", m.for_task, m.reason));
  urgent_ = true;
}

void ViewModel::on_refusal(const ffrig_lcm::tuner_refusal_t& m) {
  task(m.task).refusal = clip(m.reason);
  event(m.utime, "refusal", fmt::format("task {}: the tuner refused it: {}", m.task, m.reason));
}

void ViewModel::on_heartbeat(const ffrig_lcm::heartbeat_t& m, std::int64_t now_ns) {
  std::string name = m.process.rfind("ffrig-", 0) == 0 ? m.process.substr(6) : m.process;
  name = clip(name);
  auto it = processes_.find(name);
  if (it == processes_.end()) {
    if (processes_.size() >= ViewLimits::kMaxProcesses) return;  // beyond: not shown
    it = processes_.emplace(name, ProcessRow{}).first;
  }
  ProcessRow& p = it->second;
  p.last = m;
  p.last.state = clip(m.state);
  p.last.last_error = clip(m.last_error);
  ++p.beats;
  p.seen_ns = now_ns;
}

void ViewModel::on_bus_problem(const std::string& what, std::int64_t refused_total) {
  refused_total_ = refused_total;
  event(0, "bus", what);
}

Liveness ViewModel::liveness(const std::string& process, std::int64_t now_ns) const {
  const auto it = processes_.find(process);
  if (it == processes_.end()) return Liveness::kGone;
  const ProcessRow& p = it->second;
  const double age_s = static_cast<double>(now_ns - p.seen_ns) * 1e-9;
  using H = ffrig_lcm::heartbeat_t;
  if (age_s <= 2 * heartbeat_period_) return Liveness::kAlive;
  // Silent after saying it was done: it ended as it should, not lost.
  const std::int8_t code = p.last.state_code;
  if (code == H::SESSION_DONE || code == H::SESSION_STOPPED) return Liveness::kFinished;
  if (code == H::STOPPED) return Liveness::kStopped;
  return age_s <= 6 * heartbeat_period_ ? Liveness::kLate : Liveness::kGone;
}

std::string ViewModel::task_line(const TaskRow& t) const {
  std::string line = fmt::format("task {:>3}  theta {}", t.task, theta_text(t.theta));
  if (t.end)
    line += fmt::format("  rms(e) {:.3e} m  max|e| {:.3e} m", t.end->error_rms, t.max_abs_e);
  if (t.update)
    line += fmt::format("  ->  {} {} (95%)", t.update->method, theta_interval_text(*t.update));
  if (t.decision)
    line += t.decision->accepted ? "  applied" : "  kept theta: " + t.decision->reason;
  else if (t.refusal)
    line += "  no update: the tuner refused the task: " + *t.refusal;
  return line;
}

std::string ViewModel::render(std::int64_t now_ns) {
  urgent_ = false;
  json tasks = json::array();
  for (const auto& [id, t] : tasks_) {
    json j = {
        {"task", id},           {"theta", numbers(t.theta)},  {"theta_text", theta_text(t.theta)},
        {"samples", t.samples}, {"servo_seen", t.servo_seen}, {"max_abs_e", t.max_abs_e},
        {"line", task_line(t)}};
    if (t.end)
      j.update({{"rms_e", number(t.end->error_rms)},
                {"rms_e_text", fmt::format("{:.3e}", t.end->error_rms)},
                {"status", t.end->status == 0 ? "complete" : "STOPPED"},
                {"usable", t.end->usable != 0},
                {"reason", t.end->reason},
                {"overruns", t.end->overruns},
                {"resends", t.end->resends},
                {"stale_y", t.end->stale_y},
                {"latency_p99_us", number(t.end->latency_p99_us)}});
    if (t.update)
      j.update({{"method", t.update->method},
                {"theta_next", numbers(t.update->theta_next)},
                {"ci95_low", numbers(t.update->ci95_low)},
                {"ci95_high", numbers(t.update->ci95_high)},
                {"interval_text", theta_interval_text(*t.update)},
                {"lambda_hat", number(t.update->residual_rms)},
                {"warnings", t.update->warnings}});
    if (t.decision)
      j["decision"] = {{"utime", t.decision->utime},  // the controller's clock, not ours
                       {"accepted", t.decision->accepted != 0},
                       {"reason", t.decision->reason},
                       {"theta", numbers(t.decision->theta)},
                       {"theta_text", theta_text(t.decision->theta)}};
    if (t.refusal) j["refusal"] = *t.refusal;
    tasks.push_back(std::move(j));
  }
  json procs = json::array();
  for (const auto& [name, p] : processes_) {
    const double age_s = static_cast<double>(now_ns - p.seen_ns) * 1e-9;
    const char* live = liveness_name(liveness(name, now_ns));
    procs.push_back(
        {{"name", name},
         {"liveness", live},
         {"pid", p.last.pid},
         {"state", p.last.state},
         {"state_code", p.last.state_code},
         {"task", p.last.task},
         {"age_s", age_s},
         {"beats", p.beats},
         {"received", p.last.received},
         {"lost", p.last.lost},
         {"decode_errors", p.last.decode_errors},
         {"last_error", p.last.last_error},
         {"line",
          fmt::format("{:<11} {:<8} pid {:>7} {:<24} task {:>5} age {:.1f} s, "
                      "received {}, lost {}, decode errors {}{}",
                      name, live, p.last.pid, p.last.state, p.last.task, age_s, p.last.received,
                      p.last.lost, p.last.decode_errors,
                      p.last.last_error.empty() ? "" : ", last error: " + p.last.last_error)}});
  }
  json events = json::array();
  for (const Event& e : events_)
    events.push_back({{"utime", e.utime}, {"kind", e.kind}, {"text", e.text}});
  json out = {{"method", method_},
              {"clock", clock_},
              {"Ts", Ts_},
              {"theta_names", theta_names_},
              {"theta0", theta0_.empty() ? json(nullptr) : numbers(theta0_)},
              {"theta0_text", theta0_.empty() ? "" : theta_text(theta0_)},
              {"tasks", std::move(tasks)},
              {"running", envelope_json(running_)},
              {"last", envelope_json(last_)},
              {"processes", std::move(procs)},
              {"events", std::move(events)},
              {"events_total", events_total_},
              {"refused_total", refused_total_}};
  return out.dump();
}

}  // namespace ffrig::view
