#include "controller_node.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/session_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <strings.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>

#include "alloc_counter.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/feedforward_guard.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"

namespace ffrig::rig {
namespace {

constexpr std::int64_t kNsPerS = 1000000000;
constexpr std::size_t kRawSlot = 1 << 16;  // bytes kept of a theta/refusal arriving mid-task
const char* const kProcesses[3] = {"plant", "logger", "tuner"};

std::int64_t seconds_ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

void sleep_until(std::int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / kNsPerS), static_cast<long>(t_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (shutdown_requested()) return;
  }
}

std::string hex_list(const Eigen::VectorXd& v) {
  std::string s;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:a}", i ? " " : "", v[i]);
  return s;
}

// Percentile of sorted data (nearest rank).
double percentile(const std::vector<std::int64_t>& sorted, double p) {
  if (sorted.empty()) return -1.0;
  const auto i = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(sorted.size() - 1),
                       std::ceil(p / 100.0 * static_cast<double>(sorted.size())) - 1));
  return static_cast<double>(sorted[i]) / 1000.0;
}

}  // namespace

ControllerNode::ControllerNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat,
                               const AuthSettings& auth)
    : ControllerNode(config, std::make_unique<RigBus>(lcm, ""), nullptr, heartbeat, auth) {}

ControllerNode::ControllerNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat,
                               const AuthSettings& auth)
    : ControllerNode(config, nullptr, &bus, heartbeat, auth) {}

ControllerNode::ControllerNode(const LoadedConfig& config, std::unique_ptr<RigBus> own_bus,
                               RigBus* bus, Heartbeat& heartbeat, const AuthSettings& auth)
    : config_(config),
      own_bus_(std::move(own_bus)),
      bus_(bus ? *bus : *own_bus_),
      lcm_(bus_.control()),
      u_bus_(bus_.sender(channel::kPlantInput)),
      servo_bus_(bus_.sender(channel::kServoBlock)),
      heartbeat_(heartbeat),
      signer_(auth),
      u_signer_(auth),
      servo_signer_(auth),
      verifier_(auth, "ffrig-controller", &heartbeat, config.process.lcm.bounds),
      reference_(reference_signal(config.rig)),
      controller_(config.rig.feedback, config.rig.basis, reference_),
      scheduler_(config.rig.estimator.method),
      theta_(config.rig.theta_init),
      names_(config.rig.basis.names()),
      Ts_ns_(seconds_ns(config.rig.Ts)),
      block_buffer_(static_cast<std::size_t>(block_.getEncodedSize()) + kTrailerBytes),
      latency_ns_(reference_.size()),
      sent_ns_(reference_.size(), 0),
      answered_(reference_.size(), 0),
      kept_(reference_.size()) {
  validate(config_.rig);
  theta_raw_.reserve(kRawSlot);
  refusal_raw_.reserve(kRawSlot);
  const int capacity = static_cast<int>(config.process.lcm.queue_capacity);
  subscribe_c<ControllerNode, &ControllerNode::on_output>(bus_.of(channel::kPlantOutput),
                                                          channel::kPlantOutput, this, capacity);
  subscribe_c<ControllerNode, &ControllerNode::on_heartbeat>(
      lcm_, std::string(channel::kHeartbeatPrefix) + ".*", this, 1000);
  subscribe_c<ControllerNode, &ControllerNode::on_theta>(lcm_, channel::kTheta, this, 1000);
  subscribe_c<ControllerNode, &ControllerNode::on_refusal>(lcm_, channel::kTunerRefusal, this,
                                                           1000);
  subscribe_c<ControllerNode, &ControllerNode::on_repair_request>(lcm_, channel::kRepairRequest,
                                                                  this, 1000);
  subscribe_c<ControllerNode, &ControllerNode::on_task_file>(lcm_, channel::kTaskFile, this, 1000);
}

// ---- handlers -------------------------------------------------------------------------------

void ControllerNode::on_output(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  heartbeat_.count_received();
  const long size = verifier_.accept(rb, channel);
  if (size < 0) return;
  if (output_.decode(rb->data, 0, static_cast<int>(size)) < 0) {
    heartbeat_.count_decode_error();
    return;
  }
  const std::int64_t now = monotonic_ns();
  const auto k = static_cast<std::size_t>(output_.k);
  const bool ours = in_task_ && output_.task == task_ && output_.k >= 0 && output_.k <= k_;
  if (ours && !answered_[k]) {
    // The first answer to u(k), in time or late: its latency counts in the percentiles, so that
    // they describe every answer and not only the punctual ones.
    answered_[k] = 1;
    latency_ns_[static_cast<std::size_t>(latency_count_++)] = now - sent_ns_[k];
  }
  if (ours && !got_y_ && output_.k == k_) {
    got_y_ = true;
    y_ = output_.y;
    y_ns_ = now;
  } else {
    ++stale_y_;
  }
}

void ControllerNode::on_heartbeat(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  if (verifier_.accept(rb, channel) < 0) return;
  // The channel names the process; no decode (it would allocate the strings).
  const std::size_t prefix = std::strlen(channel::kHeartbeatPrefix);
  const std::size_t length = std::strlen(channel);
  for (int i = 0; i < 3; ++i) {
    const char* p = kProcesses[i];
    if (length == prefix + std::strlen(p) && strncasecmp(channel + prefix, p, std::strlen(p)) == 0)
      seen_ns_[static_cast<std::size_t>(i)] = monotonic_ns();
  }
}

namespace {
// Between tasks: decode now. During a task: keep the bytes (no allocation, capacity reserved).
template <class Message>
void take_control_message(const lcm_recv_buf_t* rb, bool in_task, std::vector<std::uint8_t>& raw,
                          bool& raw_pending, std::int64_t& dropped, std::vector<Message>& inbox,
                          Heartbeat& heartbeat, const char* channel, const MessageBounds& bounds) {
  heartbeat.count_received();
  if (in_task) {
    if (raw_pending || rb->data_size > raw.capacity()) {
      ++dropped;
      return;
    }
    raw.assign(static_cast<const std::uint8_t*>(rb->data),
               static_cast<const std::uint8_t*>(rb->data) + rb->data_size);
    raw_pending = true;
    return;
  }
  try {
    Message m;
    std::string why;
    if (!decode_bounded(m, rb->data, rb->data_size, bounds, channel, why)) {
      heartbeat.count_decode_error();
      fmt::print(stderr, "ffrig-controller: {}; ignored\n", why);
      return;
    }
    inbox.push_back(std::move(m));
  } catch (const std::exception& e) {
    heartbeat.count_decode_error();
    fmt::print(stderr, "ffrig-controller: a message on {} is corrupt ({}); ignored\n", channel,
               e.what());
  }
}
}  // namespace

void ControllerNode::on_theta(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  lcm_recv_buf_t payload;
  if (!verifier_.accept(rb, channel, payload)) return;
  if (in_task_ && !theta_raw_pending_) arrived_during_task_ = task_;
  take_control_message(&payload, in_task_, theta_raw_, theta_raw_pending_, raw_dropped_,
                       theta_inbox_, heartbeat_, channel::kTheta, config_.process.lcm.bounds);
}

void ControllerNode::on_refusal(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  lcm_recv_buf_t payload;
  if (!verifier_.accept(rb, channel, payload)) return;
  take_control_message(&payload, in_task_, refusal_raw_, refusal_raw_pending_, raw_dropped_,
                       refusal_inbox_, heartbeat_, channel::kTunerRefusal,
                       config_.process.lcm.bounds);
}

// ---- the session ------------------------------------------------------------------------------

bool ControllerNode::wait_for_processes() {
  const auto& wait_for = config_.process.controller.wait_for;
  if (wait_for.empty()) return true;
  heartbeat_.set_state(state::kWaitingForProcesses);
  fmt::print("ffrig-controller: waiting for {} (heartbeats on {}*)\n", fmt::join(wait_for, ", "),
             channel::kHeartbeatPrefix);
  std::fflush(stdout);
  const std::int64_t deadline =
      monotonic_ns() + seconds_ns(config_.process.controller.startup_timeout);
  for (;;) {
    std::vector<std::string> missing;
    for (const std::string& p : wait_for)
      for (int i = 0; i < 3; ++i)
        if (p == kProcesses[i] && seen_ns_[static_cast<std::size_t>(i)] == 0) missing.push_back(p);
    if (missing.empty()) return true;
    if (shutdown_requested()) return false;
    if (monotonic_ns() > deadline) {
      std::vector<std::string> detail;
      for (const auto& p : missing)
        detail.push_back(fmt::format("ffrig-{} (on {})", p, heartbeat_channel(p)));
      fmt::print(stderr,
                 "ffrig-controller: no heartbeat from {} within {} s on bus {}; start it, or drop "
                 "it from [controller] wait_for in {}\n",
                 fmt::join(detail, ", "), config_.process.controller.startup_timeout,
                 config_.process.lcm.url, config_.path);
      return false;
    }
    bus_.handle_within(50'000'000);
  }
}

int ControllerNode::run() {
  const auto& cs = config_.process.controller;
  if (!wait_for_processes()) {
    heartbeat_.set_state(state::kNoProcesses);
    heartbeat_.beat_now();
    write_summary(false);
    publish_session_end(false, "processes missing at start-up ([controller] wait_for)");
    return 3;
  }
  fmt::print(
      "ffrig-controller: {} of {} tasks x {} samples, {} clock, method {}, theta = {}\n",
      cs.frozen ? "frozen evaluation ([controller] frozen: theta fixed, nothing tuned)" : "session",
      config_.rig.tasks, reference_.size(), clock_mode_name(cs.clock),
      method_name(config_.rig.estimator.method), format_theta(theta_));
  std::fflush(stdout);
  // LCM (GLib) allocates an instance's locks on its first publish and its first dispatch: here,
  // not in the first task. The y instance dispatches only its subscription's channel, so it gets
  // one y of no task (task -1: counted as stale and forgotten at the task start).
  bus_.warm_up(0);
  output_.task = -1;
  output_.k = -1;
  const int warm = output_.encode(input_buffer_.data(), 0, static_cast<int>(input_buffer_.size()));
  u_signer_.publish_encoded(bus_.of(channel::kPlantOutput), channel::kPlantOutput,
                            input_buffer_.data(), static_cast<std::size_t>(warm),
                            input_buffer_.size());
  bus_.warm_up(50'000'000);
  bool complete = true;
  std::string stopped_because;  // for the session end message
  for (std::int64_t task = resume_session(); task < config_.rig.tasks; ++task) {
    if (shutdown_requested()) {
      complete = false;
      stopped_because = "shut down (SIGINT/SIGTERM)";
      break;
    }
    write_progress(task + 1);  // the id is used from now on, even if this process dies
    const TaskResult result = run_task(task);
    const auto& end = result.end;
    signer_.publish(lcm_, channel::kTaskEnd, end);
    kept_end_ = end;
    fmt::print(
        "ffrig-controller: task {} {}: {}/{} samples, theta = {}, rms(e) = {:.3e} m, {:.3f} s, "
        "u->y p50 {:.0f} us p99 {:.0f} us max {:.0f} us, late ticks {} (at most {:.0f} us behind), "
        "resends {}, loop allocations {}{}\n",
        task, end.status == 0 ? "done" : "STOPPED", end.samples_closed, end.samples,
        format_theta(theta_), end.error_rms, end.duration_s, end.latency_p50_us, end.latency_p99_us,
        end.latency_max_us, end.overruns, result.behind_max_us, end.resends, end.loop_allocations,
        end.usable ? "" : "; unusable for tuning: " + end.reason);
    std::fflush(stdout);
    nlohmann::json t = {{"task", task},
                        {"theta", to_std(theta_)},
                        {"theta_hex", hex_list(theta_)},
                        {"status", end.status},
                        {"usable", end.usable != 0},
                        {"reason", end.reason},
                        {"samples_closed", end.samples_closed},
                        {"error_rms", end.error_rms},
                        {"overruns", end.overruns},
                        {"resends", end.resends},
                        {"stale_y", end.stale_y},
                        {"loop_allocations", end.loop_allocations},
                        {"latency_p50_us", end.latency_p50_us},
                        {"latency_p99_us", end.latency_p99_us},
                        {"latency_p999_us", result.latency_p999_us},
                        {"latency_max_us", end.latency_max_us},
                        {"behind_max_us", result.behind_max_us},
                        {"duration_s", end.duration_s}};
    summary_tasks_.push_back(t);
    drain_during_task_messages();
    settle_task_file(end);  // theta messages arriving meanwhile wait in the inbox
    if (end.status == static_cast<std::int8_t>(TaskStatus::kShutdown)) {
      complete = false;
      stopped_because = fmt::format("task {} stopped: {}", task, end.reason);
      break;
    }
    if (!end.usable) {
      scheduler_.reset();
      if (end.status == static_cast<std::int8_t>(TaskStatus::kPlantSilent) &&
          !wait_for_plant(monotonic_ns())) {
        complete = false;
        stopped_because = fmt::format("the plant fell silent in task {} and did not return", task);
        break;
      }
      continue;
    }
    if (cs.frozen) {  // an evaluation: theta_init throughout, no update waited for or applied
      refuse_thetas_while_frozen(task);
      continue;
    }
    const auto due = scheduler_.task_finished(task, theta_);
    if (!due) continue;  // m2: the first task of a pair; the next one runs with the same theta
    const AfterTask after = await_update(*due, result.last_sample_ns);
    if (after == AfterTask::kStop) {
      complete = false;
      stopped_because = fmt::format("no usable theta after task {} ([controller] no_theta)", task);
      break;
    }
    if (after == AfterTask::kConverged) {  // stop = "end": tuning is done, the session too
      fmt::print(
          "ffrig-controller: tuning converged after task {}; the session ends (stop = "
          "\"end\")\n",
          converged_after_);
      break;
    }
  }
  heartbeat_.set_state(complete ? state::kSessionDone : state::kSessionStopped);
  heartbeat_.beat_now();
  fmt::print("ffrig-controller: session {}; final theta = {}\n",
             complete ? "complete" : "stopped early", format_theta(theta_));
  write_summary(complete);
  publish_session_end(complete, stopped_because);
  return complete ? 0 : 4;
}

void ControllerNode::send_input(std::int64_t k, double u, bool resend) {
  input_.utime = utime_now();
  input_.task = task_;
  input_.k = k;
  input_.u = u;
  input_.resend = resend ? 1 : 0;
  const int n = input_.encode(input_buffer_.data(), 0, static_cast<int>(input_buffer_.size()));
  u_signer_.publish_encoded(u_bus_, channel::kPlantInput, input_buffer_.data(),
                            static_cast<std::size_t>(n), input_buffer_.size());
}

void ControllerNode::send_block(std::int64_t task) noexcept {
  if (block_.n == 0) return;
  for (std::int32_t i = block_.n; i < ffrig_lcm::servo_block_t::CAPACITY; ++i)
    block_.samples[i] = ffrig_lcm::servo_sample_t{};
  block_.utime = utime_now();
  block_.task = task;
  const int n = block_.encode(block_buffer_.data(), 0, static_cast<int>(block_buffer_.size()));
  if (n > 0)
    servo_signer_.publish_encoded(servo_bus_, channel::kServoBlock, block_buffer_.data(),
                                  static_cast<std::size_t>(n), block_buffer_.size());
  block_.n = 0;
}

ControllerNode::TaskResult ControllerNode::run_task(std::int64_t task) {
  const auto& cs = config_.process.controller;
  const bool realtime = cs.clock == ClockMode::kRealtime;
  const auto n = static_cast<std::int64_t>(reference_.size());

  controller_.begin_task(theta_);
  ffrig_lcm::task_start_t start =
      make_task_start(config_.rig, clock_mode_name(cs.clock), task, theta_, reference_);
  start.utime = utime_now();
  start.theta_latency_us = last_theta_latency_us_;
  signer_.publish(lcm_, channel::kTaskStart, start);
  kept_start_ = start;  // for repairs: a logger that missed it asks again
  heartbeat_.set_task(task);
  heartbeat_.set_state(state::kRunningTask);

  TaskResult result;
  ffrig_lcm::task_end_t& end = result.end;
  end.task = task;
  end.n_theta = static_cast<int32_t>(theta_.size());
  end.theta = to_std(theta_);
  end.samples = n;
  std::string reason;  // filled after the loop (allocation)
  std::int64_t sent = 0, closed = 0, overruns = 0, resends = 0, behind_max_ns = 0;
  double sum_e2 = 0.0;
  TaskStatus status = TaskStatus::kComplete;
  std::int64_t stopped_at = -1;
  const std::int64_t plant_timeout = seconds_ns(cs.plant_timeout);
  const std::int64_t resend_after = seconds_ns(cs.resend_after);

  task_ = task;
  stale_y_ = 0;
  got_y_ = false;
  y_ = 0.0;
  in_task_ = true;
  bus_.handle_ready();  // stale answers from an earlier task are counted before the clock starts
  stale_y_ = 0;
  latency_count_ = 0;
  std::fill(answered_.begin(), answered_.end(), 0);
  begin_counting_allocations();
  const std::int64_t t0 = monotonic_ns() + (realtime ? 1'000'000 : 0);
  std::int64_t last_y_ns = t0;
  for (std::int64_t k = 0; k < n; ++k) {
    if (shutdown_requested()) {
      status = TaskStatus::kShutdown;
      stopped_at = k;
      break;
    }
    // The clock (README, "The realtime clock"): tick k is due at t0 + k Ts on an absolute
    // schedule. A tick whose time has passed (the previous y came late) fires at once, so the
    // loop catches up by itself. In both clocks the loop then waits for y(k) itself, re-sending
    // u(k) while it is missing: the data of a sample never depend on when it arrived, and a
    // realtime session gives lockstep's theta sequence bit for bit. Lateness is only counted.
    if (realtime) sleep_until(t0 + k * Ts_ns_);
    kill_point_.at(task, k);
    k_ = k;
    got_y_ = false;
    const double u = controller_.control();
    send_input(k, u, false);
    const std::int64_t sent_ns = monotonic_ns();
    sent_ns_[static_cast<std::size_t>(k)] = sent_ns;
    ++sent;
    // A full block goes out while the plant works on u(k): the send is off the round trip.
    if (block_full()) send_block(task);
    const std::int64_t silent_at = sent_ns + plant_timeout;
    std::int64_t resend_at = sent_ns + resend_after;
    for (;;) {
      if (got_y_) break;
      const std::int64_t now = monotonic_ns();
      if (now >= silent_at) break;
      if (now >= resend_at) {
        send_input(k, u, true);
        ++resends;
        resend_at += resend_after;
      }
      if (shutdown_requested()) break;
      bus_.handle_within(std::min(silent_at, resend_at) - now);
    }
    if (!got_y_) {
      status = shutdown_requested() ? TaskStatus::kShutdown : TaskStatus::kPlantSilent;
      stopped_at = k;
      break;
    }
    last_y_ns = y_ns_;
    // Late: y(k) came after the next tick was due. Counted and marked, never held.
    const std::int64_t behind = y_ns_ - (t0 + (k + 1) * Ts_ns_);
    const bool late = realtime && behind > 0;
    if (late) {
      ++overruns;
      behind_max_ns = std::max(behind_max_ns, behind);
    }
    controller_.measure(y_);
    const ServoSample& s = controller_.last();
    sum_e2 += s.e * s.e;
    servo_.utime = utime_now();
    servo_.task = task;
    servo_.k = s.k;
    servo_.r = s.r;
    servo_.u_ff = s.u_ff;
    servo_.u_fb = s.u_fb;
    servo_.u = s.u;
    servo_.y = s.y;
    servo_.e = s.e;
    servo_.late = late ? 1 : 0;
    add_to_block(servo_);
    kept_[static_cast<std::size_t>(k)] = servo_;  // plain fields: a copy, no allocation
    ++closed;
  }
  send_block(task);  // the rest, before the task end
  const std::int64_t t_end = monotonic_ns();
  end.loop_allocations = end_counting_allocations();
  bus_.handle_ready();  // answers that arrived after the last tick still count, as late ones
  in_task_ = false;

  std::sort(latency_ns_.begin(), latency_ns_.begin() + latency_count_);
  const std::vector<std::int64_t> sorted(latency_ns_.begin(), latency_ns_.begin() + latency_count_);
  end.utime = utime_now();
  end.samples_sent = sent;
  end.samples_closed = closed;
  end.status = static_cast<std::int8_t>(status);
  end.overruns = overruns;
  end.resends = resends;
  end.stale_y = stale_y_;
  end.latency_p50_us = percentile(sorted, 50);
  end.latency_p99_us = percentile(sorted, 99);
  end.latency_max_us = sorted.empty() ? -1.0 : static_cast<double>(sorted.back()) / 1000.0;
  result.latency_p999_us = percentile(sorted, 99.9);
  result.behind_max_us = static_cast<double>(behind_max_ns) / 1000.0;
  end.error_rms = closed > 0 ? std::sqrt(sum_e2 / static_cast<double>(closed)) : 0.0;
  end.duration_s = static_cast<double>(t_end - t0) / 1e9;
  if (status == TaskStatus::kPlantSilent)
    reason = fmt::format(
        "stopped at sample {}: no y(k) from the plant on {} for {} s (is ffrig-plant running?)",
        stopped_at, channel::kPlantOutput, cs.plant_timeout);
  else if (status == TaskStatus::kShutdown)
    reason = fmt::format("stopped at sample {} by a shutdown signal", stopped_at);
  end.usable = reason.empty() ? 1 : 0;
  end.reason = reason;
  result.last_sample_ns = last_y_ns;
  if (status == TaskStatus::kPlantSilent) {
    fmt::print(stderr, "ffrig-controller: task {} {}; no theta will be computed from it\n", task,
               reason);
    heartbeat_.set_last_error(fmt::format("task {} {}", task, reason));
  }
  heartbeat_.set_state(state::kBetweenTasks);
  return result;
}

void ControllerNode::drain_during_task_messages() {
  auto decode_raw = [&](std::vector<std::uint8_t>& raw, bool& pending, auto& inbox,
                        const char* channel) {
    if (!pending) return;
    pending = false;
    using Message = typename std::decay_t<decltype(inbox)>::value_type;
    Message m;
    std::string why;
    if (decode_bounded(m, raw.data(), raw.size(), config_.process.lcm.bounds, channel, why)) {
      inbox.push_back(std::move(m));
      return;
    }
    heartbeat_.count_decode_error();
    fmt::print(stderr, "ffrig-controller: {}; ignored\n", why);
  };
  decode_raw(theta_raw_, theta_raw_pending_, theta_inbox_, channel::kTheta);
  decode_raw(refusal_raw_, refusal_raw_pending_, refusal_inbox_, channel::kTunerRefusal);
  for (const auto& m : theta_inbox_) {
    if (repeated_theta(m)) continue;
    const std::string reason = fmt::format(
        "theta from task {} arrived while task {} ran; theta changes only between "
        "tasks and must come from the task just run",
        m.task, arrived_during_task_);
    decide(m.task, arrived_during_task_, false, reason);
  }
  theta_inbox_.clear();
  refusal_inbox_.clear();
  if (raw_dropped_ > 0) {
    fmt::print(stderr,
               "ffrig-controller: {} theta/refusal messages arrived during a task and were "
               "dropped\n",
               raw_dropped_);
    raw_dropped_ = 0;
  }
}

std::string ControllerNode::wrong_update(const ffrig_lcm::theta_update_t& m,
                                         const UpdateScheduler::Due& due) const {
  const bool pair = due.second >= 0;
  if (m.task != due.first || (pair && m.second_task != due.second) ||
      (!pair && m.second_task >= 0)) {
    const std::string from = m.second_task >= 0
                                 ? fmt::format("tasks {} and {}", m.task, m.second_task)
                                 : fmt::format("task {}", m.task);
    const std::string want = pair ? fmt::format("tasks {} and {}", due.first, due.second)
                                  : fmt::format("task {}", due.first);
    return fmt::format("it was computed from {}, the controller waits for an update from {}", from,
                       want);
  }
  if (m.method != method_name(config_.rig.estimator.method))
    return fmt::format("it was computed with method '{}', the session tunes with '{}'", m.method,
                       method_name(config_.rig.estimator.method));
  if (m.n_theta != theta_.size() || m.theta_prev.size() != static_cast<std::size_t>(theta_.size()))
    return fmt::format("it has {} parameters, the basis {}", m.n_theta, theta_.size());
  if (to_vector(m.theta_prev) != theta_)
    return fmt::format("its theta_prev {} is not the theta {} the task ran with",
                       format_theta(to_vector(m.theta_prev)), format_theta(theta_));
  return "";
}

void ControllerNode::decide(std::int64_t from_task, std::int64_t for_task, bool accepted,
                            const std::string& reason) {
  ffrig_lcm::theta_decision_t d{};
  d.utime = utime_now();
  d.task = from_task;
  d.for_task = for_task;
  d.accepted = accepted ? 1 : 0;
  d.reason = reason;
  d.n_theta = static_cast<int32_t>(theta_.size());
  d.theta = to_std(theta_);
  signer_.publish(lcm_, channel::kThetaDecision, d);
  if (accepted)
    fmt::print("ffrig-controller: theta from task {} applied: theta = {}\n", from_task,
               format_theta(theta_));
  else
    fmt::print(stderr,
               "ffrig-controller: theta message from task {} rejected: {}; theta stays {}\n",
               from_task, reason, format_theta(theta_));
  std::fflush(stdout);
  if (!summary_tasks_.empty() && for_task == summary_tasks_.back()["task"].get<std::int64_t>()) {
    summary_tasks_.back()["decisions"].push_back(
        {{"from_task", from_task}, {"accepted", accepted}, {"reason", reason}});
    summary_tasks_.back()["theta_after"] = to_std(theta_);
    summary_tasks_.back()["theta_after_hex"] = hex_list(theta_);
  }
}

ControllerNode::AfterTask ControllerNode::await_update(const UpdateScheduler::Due& due,
                                                       std::int64_t last_sample_ns) {
  const auto& cs = config_.process.controller;
  heartbeat_.set_state(state::kWaitingForTheta);
  std::int64_t deadline = monotonic_ns() + seconds_ns(cs.theta_timeout);
  std::int64_t next_reask = monotonic_ns() + seconds_ns(cs.theta_reask_after);
  const std::int64_t for_task = due.second >= 0 ? due.second : due.first;
  // A theta the guard refuses is not an answer: anyone on the bus can send one for the right
  // task, so the controller keeps waiting for an acceptable one until the deadline.
  bool guard_refused = false;
  for (;;) {
    for (const auto& m : theta_inbox_) {
      if (repeated_theta(m)) continue;
      const std::string wrong = wrong_update(m, due);
      if (!wrong.empty()) {
        decide(m.task, for_task, false, wrong);
        continue;
      }
      // The stop rule (core/stop_rule.hpp), as the in-process session applies it.
      Eigen::MatrixXd cov(theta_.size(), theta_.size());
      for (Eigen::Index i = 0; i < cov.rows(); ++i)
        for (Eigen::Index j = 0; j < cov.cols(); ++j)
          cov(i, j) = m.covariance[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      const StopVerdict stop = apply_stop_rule(config_.rig.stop, to_vector(m.delta), cov,
                                               theta_covariance_, for_task, converged_after_);
      if (stop.converged)
        fmt::print(
            "ffrig-controller: converged after task {} (Wald T = {:.3g} <= {:.3g} at level "
            "{:g}; stop = \"{}\")\n",
            for_task, stop.wald.statistic, stop.wald.critical, config_.rig.stop.level,
            stop_policy_name(config_.rig.stop.policy));
      if (stop.keep_theta) {
        // keep / end: the insignificant update and every later one leave theta as it is.
        decide(m.task, for_task, false,
               fmt::format("converged after task {} (stop = \"{}\"): theta kept", converged_after_,
                           stop_policy_name(config_.rig.stop.policy)));
        theta_inbox_.clear();
        refusal_inbox_.clear();
        return stop.end_session ? AfterTask::kConverged : AfterTask::kContinue;
      }
      UpdateDecision verdict = check_update(config_.rig.limits, theta_, to_vector(m.theta_next),
                                            names_, to_vector(m.std));
      // A rational Cff(theta) with an unstable A(theta) is never applied (feedforward_guard.hpp).
      if (const std::string unstable =
              unstable_feedforward(config_.rig.basis, to_vector(m.theta_next));
          verdict.accepted && !unstable.empty())
        verdict = {false, unstable};
      if (!verdict.accepted) {
        decide(m.task, for_task, false, verdict.reason + "; still waiting for an acceptable theta");
        guard_refused = true;
        continue;
      }
      last_theta_latency_us_ = (monotonic_ns() - last_sample_ns) / 1000;
      theta_ = to_vector(m.theta_next);
      theta_covariance_ = cov;
      canonicalize_zeros(theta_);
      decide(m.task, for_task, true, "");
      fmt::print("ffrig-controller: last sample of task {} -> theta decided: {:.1f} ms\n", for_task,
                 static_cast<double>(last_theta_latency_us_) / 1000.0);
      theta_inbox_.clear();
      refusal_inbox_.clear();
      return stop.end_session ? AfterTask::kConverged : AfterTask::kContinue;
    }
    theta_inbox_.clear();
    for (const auto& r : refusal_inbox_) {
      if (r.task == due.first || r.task == due.second) {
        const std::string why = fmt::format("the tuner refused task {}: {}", r.task, r.reason);
        refusal_inbox_.clear();
        return no_theta(due, why);
      }
      fmt::print(stderr, "ffrig-controller: tuner refusal for task {} ignored (waiting on {})\n",
                 r.task, for_task);
    }
    refusal_inbox_.clear();
    if (shutdown_requested()) return AfterTask::kStop;
    reask_theta(next_reask);
    if (monotonic_ns() >= deadline) {
      if (guard_refused) {
        // A theta for the task came and the guard refused it: the next task runs with the same
        // theta, whatever the no-theta policy (the tuner has answered; none better will come).
        decide(-1, for_task, false,
               fmt::format("no acceptable theta from task {} within {} s; the next task runs "
                           "with the same theta",
                           for_task, cs.theta_timeout));
        return AfterTask::kContinue;
      }
      const std::string why = fmt::format("no theta from task {} within {} s on {}", for_task,
                                          cs.theta_timeout, channel::kTheta);
      if (cs.no_theta == NoThetaPolicy::kWait) {
        fmt::print(stderr, "ffrig-controller: {}; no-theta policy 'wait': still waiting\n", why);
        deadline = monotonic_ns() + seconds_ns(cs.theta_timeout);
      } else {
        return no_theta(due, why);
      }
    }
    bus_.handle_within(20'000'000);
  }
}

void ControllerNode::refuse_thetas_while_frozen(std::int64_t task) {
  bus_.handle_ready();  // what has arrived so far; nothing is waited for
  for (const auto& m : theta_inbox_) {
    if (repeated_theta(m)) continue;
    decide(m.task, task, false,
           "frozen evaluation ([controller] frozen); theta stays [tuning] theta_init");
  }
  theta_inbox_.clear();
  refusal_inbox_.clear();  // nothing was asked for: a refusal changes nothing
}

ControllerNode::AfterTask ControllerNode::no_theta(const UpdateScheduler::Due& due,
                                                   const std::string& why) {
  const auto policy = config_.process.controller.no_theta;
  const std::int64_t for_task = due.second >= 0 ? due.second : due.first;
  if (policy == NoThetaPolicy::kWait) {
    // A refusal is an answer: waiting longer would never bring a theta for this task.
    decide(-1, for_task, false,
           why +
               "; no-theta policy 'wait' cannot apply to a refused task: "
               "the next task runs with the same theta");
    return AfterTask::kContinue;
  }
  if (policy == NoThetaPolicy::kRepeat) {
    decide(-1, for_task, false,
           why + "; no-theta policy 'repeat': the next task runs with the same theta");
    return AfterTask::kContinue;
  }
  decide(-1, for_task, false, why + "; no-theta policy 'stop': the session ends");
  return AfterTask::kStop;
}

bool ControllerNode::wait_for_plant(std::int64_t since_ns) {
  heartbeat_.set_state(state::kWaitingForPlant);
  fmt::print(stderr, "ffrig-controller: waiting for the plant to come back (heartbeat on {})\n",
             heartbeat_channel("plant"));
  std::int64_t next_note = monotonic_ns() + 5 * kNsPerS;
  while (!shutdown_requested()) {
    if (seen_ns_[0] > since_ns) {
      fmt::print("ffrig-controller: the plant is back\n");
      return true;
    }
    if (monotonic_ns() > next_note) {
      fmt::print(stderr, "ffrig-controller: still no plant heartbeat\n");
      next_note += 5 * kNsPerS;
    }
    bus_.handle_within(50'000'000);
  }
  return false;
}

void ControllerNode::publish_session_end(bool complete, const std::string& reason) {
  ffrig_lcm::session_end_t m{};
  m.utime = utime_now();
  m.complete = complete ? 1 : 0;
  m.reason = reason;
  m.tasks_planned = static_cast<std::int64_t>(config_.rig.tasks);
  m.tasks_run = static_cast<std::int64_t>(summary_tasks_.size());
  m.updates_applied = m.updates_refused = 0;
  for (const auto& t : summary_tasks_)
    if (t.contains("decisions"))
      for (const auto& d : t["decisions"])
        ++(d["accepted"].get<bool>() ? m.updates_applied : m.updates_refused);
  m.converged_after = converged_after_;
  m.n_theta = static_cast<std::int32_t>(theta_.size());
  m.final_theta = to_std(theta_);
  m.frozen = config_.process.controller.frozen ? 1 : 0;
  signer_.publish(lcm_, channel::kSessionEnd, m);
}

void ControllerNode::write_summary(bool complete) const {
  const std::string& path = config_.process.controller.summary;
  if (path.empty()) return;
  // The outcome in numbers, so that a report cannot call a session that tuned nothing a success.
  std::int64_t applied = 0, refused = 0;
  for (const auto& t : summary_tasks_)
    if (t.contains("decisions"))
      for (const auto& d : t["decisions"]) ++(d["accepted"].get<bool>() ? applied : refused);
  nlohmann::json j = {{"complete", complete},
                      {"finished", !writing_progress_},
                      {"tasks_run", summary_tasks_.size()},
                      {"updates_applied", applied},
                      {"updates_refused", refused},
                      {"next_task", next_task_},
                      {"repairs_sent", repairs_sent_},
                      {"method", method_name(config_.rig.estimator.method)},
                      {"clock", clock_mode_name(config_.process.controller.clock)},
                      {"seed", config_.rig.seed},
                      {"tasks", summary_tasks_},
                      {"final_theta", to_std(theta_)},
                      {"final_theta_hex", hex_list(theta_)},
                      {"converged_after", converged_after_},
                      {"frozen", config_.process.controller.frozen}};
  // Replaced whole (a temporary file renamed): a restarted controller reads it to resume.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    out.flush();
    if (!out) {
      fmt::print(stderr, "ffrig-controller: cannot write the summary {}\n", tmp);
      return;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    fmt::print(stderr, "ffrig-controller: cannot write the summary {}: {}\n", path,
               std::strerror(errno));
}

}  // namespace ffrig::rig
