#include "task_loop.hpp"

#include <fmt/format.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <ctime>

#include "alloc_counter.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/shutdown.hpp"
#include "ffrig/session.hpp"

namespace ffrig::rig {
namespace {

using Status = ffrig_lcm::task_end_t;  // its STATUS_* constants (lcmtypes/task_end_t.lcm)

constexpr std::int64_t kNsPerS = 1000000000;
// How long a multi-axis controller at SCHED_FIFO waits for y(k) on its CPU after sending u(k),
// before it sleeps in ppoll (TaskLoop::spin_for_answers). Asleep, each of the six controllers
// was woken by the plant's one answer; on the 2-core guest a wake-up, of an idle vCPU above
// all, put tens of microseconds on every axis's round trip (u->y p50 106-127 us with the sleep,
// 60-72 us on the CPU: docs/performance.md). Yielding between looks lets the plant and the
// other controllers queued on this CPU at the same priority run. 200 us covers the 6-axis
// round trip's p99 on that machine; it bounds what a plant that does not answer (a lost y, a
// stall) costs this CPU per u sent.
constexpr std::int64_t kAnswerSpinNs = 200'000;

void sleep_until(std::int64_t t_ns) {
  // A tick already due (catching up after a late y) fires at once, without the kernel: a
  // clock_nanosleep into the past arms an expired timer and mostly switches out until its
  // interrupt wakes the thread again (measured: the 6-axis rig's ticks while catching up came
  // 185 us apart with it, 135 us without; docs/performance.md).
  if (monotonic_ns() >= t_ns) return;
  timespec ts{static_cast<time_t>(t_ns / kNsPerS), static_cast<long>(t_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (shutdown_requested()) return;
  }
}

// Percentile of sorted data (nearest rank).
double percentile(const std::vector<std::int64_t>& sorted, double p) {
  if (sorted.empty()) return -1.0;
  const auto i = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(sorted.size() - 1),
                       std::ceil(p / 100.0 * static_cast<double>(sorted.size())) - 1));
  return static_cast<double>(sorted[i]) / 1000.0;
}

// The monotonic time of the plant's step whose answer came at `received_ns` (monotonic) and
// carries the plant's CLOCK_REALTIME stamp `utime` [us]: the same instant on every axis's host
// (its clock synchronised), whatever the bus's delay to this one.
std::int64_t agreed_t0(std::int64_t received_ns, std::int64_t utime) {
  const std::int64_t now_mono = monotonic_ns();
  const std::int64_t now_real_us = utime_now();
  const std::int64_t t0 = now_mono - (now_real_us - utime) * 1000;
  // A stamp from the future (clocks apart) or older than the answer's arrival by more than a
  // second is not believed: the arrival stands in.
  return t0 > received_ns || received_ns - t0 > kNsPerS ? received_ns : t0;
}

}  // namespace

TaskLoop::TaskLoop(ControllerPorts ports, const AuthSettings& auth, ServoBlocks& blocks,
                   KeptTask& kept)
    : ports_(ports),
      u_bus_(ports.bus.sender(channel::kPlantInput)),
      u_signer_(auth),
      blocks_(blocks),
      kept_(kept),
      // A multi-axis rig: the axis's reference from the stage's config (its one-axis view's
      // [rig] reference is not where it lives).
      reference_(ports.axis ? ports.axis->reference.at(ports.axis->axis)
                            : reference_signal(ports.config.rig)),
      controller_(ports.config.rig.feedback, ports.config.rig.basis, reference_),
      Ts_ns_(seconds_ns(ports.config.rig.Ts)),
      answer_spin_ns_(ports.axis && sched_getscheduler(0) == SCHED_FIFO ? kAnswerSpinNs : 0),
      latency_ns_(reference_.size()),
      sent_ns_(reference_.size(), 0),
      answered_(reference_.size(), 0) {
  kept_.samples.resize(reference_.size());
  if (ports.axis) {
    axis_.emplace(ports.axis->model, ports.axis->axis, ports.axis->reference);
    if (!axis_->decentralised())
      throw ConfigError(fmt::format(
          "axis {}: Cfb has a coupling entry in its row; each axis's controller closes its own "
          "loop in the rig (its u(k) cannot wait for another axis's e(k))",
          ports.axis->name()));
  }
}

void TaskLoop::on_output(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  ports_.heartbeat.count_received();
  const long size = ports_.verifier.accept(rb, channel);
  if (size < 0) return;
  if (output_.decode(rb->data, 0, static_cast<int>(size)) < 0) {
    ports_.heartbeat.count_decode_error();
    return;
  }
  take_answer(output_.task, output_.k, output_.y, output_.utime);
}

void TaskLoop::on_stage_output(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  ports_.heartbeat.count_received();
  const long size = ports_.verifier.accept(rb, channel);
  if (size < 0 || !axis_) return;
  if (stage_.decode(rb->data, 0, static_cast<int>(size)) < 0) {
    ports_.heartbeat.count_decode_error();
    return;
  }
  const std::size_t a = ports_.axis->axis;
  const std::size_t n_axes = ports_.axis->model.axis_names.size();
  if (stage_.n_axes != static_cast<std::int8_t>(n_axes)) {
    // Authentic, yet not this stage's: a plant of another config on the rig's key.
    ports_.heartbeat.count_decode_error();
    if (++stage_refused_ <= 10)
      fmt::print(stderr,
                 "ffrig-controller --axis {}: refused a message on {}: it answers {} axes, the "
                 "stage has {} (task {}, k = {}); dropped ({} so far)\n",
                 ports_.axis->name(), channel, int{stage_.n_axes}, n_axes, stage_.task, stage_.k,
                 stage_refused_);
    return;
  }
  if (stage_.answered[a] == 0) return;  // another axis's repeat, or this axis's y(k) lost
  take_answer(stage_.task, stage_.k, stage_.y[a], stage_.utime);
}

void TaskLoop::take_answer(std::int64_t task, std::int64_t k_answered, double y,
                           std::int64_t utime) noexcept {
  const std::int64_t now = monotonic_ns();
  const auto k = static_cast<std::size_t>(k_answered);
  const bool ours = in_task_ && task == task_ && k_answered >= 0 && k_answered <= k_;
  if (ours && !answered_[k]) {
    // The first answer to u(k), in time or late: its latency counts in the percentiles, so that
    // they describe every answer and not only the punctual ones.
    answered_[k] = 1;
    latency_ns_[static_cast<std::size_t>(latency_count_++)] = now - sent_ns_[k];
  }
  if (ours && !got_y_ && k_answered == k_) {
    got_y_ = true;
    y_ = y;
    y_ns_ = now;
    y_utime_ = utime;
  } else {
    ++stale_y_;
  }
}

void TaskLoop::warm_up() {
  // The y instance dispatches only its subscription's channel, so it gets one y of no task
  // (task -1: counted as stale and forgotten at the task start).
  ports_.bus.warm_up(0);
  output_.task = -1;
  output_.k = -1;
  // A multi-axis rig: a stage answer of no task that answers no axis (every controller that
  // hears it drops it uncounted).
  stage_.task = -1;
  stage_.k = -1;
  stage_.n_axes = axis_ ? static_cast<std::int8_t>(ports_.axis->model.axis_names.size()) : 0;
  const char* y_channel = axis_ ? channel::kStageOutput : channel::kPlantOutput;
  const int warm =
      axis_ ? stage_.encode(input_buffer_.data(), 0, static_cast<int>(input_buffer_.size()))
            : output_.encode(input_buffer_.data(), 0, static_cast<int>(input_buffer_.size()));
  u_signer_.publish_encoded(ports_.bus.sender(y_channel), y_channel, input_buffer_.data(),
                            static_cast<std::size_t>(warm), input_buffer_.size());
  ports_.bus.warm_up(50'000'000);
}

void TaskLoop::send_input(std::int64_t k, double u, bool resend) {
  input_.utime = utime_now();
  input_.task = task_;
  input_.k = k;
  input_.u = u;
  input_.resend = resend ? 1 : 0;
  const int n = input_.encode(input_buffer_.data(), 0, static_cast<int>(input_buffer_.size()));
  u_signer_.publish_encoded(u_bus_, channel::kPlantInput, input_buffer_.data(),
                            static_cast<std::size_t>(n), input_buffer_.size());
}

TaskResult TaskLoop::run(std::int64_t task, const Eigen::VectorXd& theta,
                         std::int64_t theta_latency_us) {
  const auto& cs = ports_.config.process.controller;
  const bool realtime = cs.clock == ClockMode::kRealtime;
  const auto n = static_cast<std::int64_t>(reference_.size());

  if (axis_)
    axis_->begin_task(theta);
  else
    controller_.begin_task(theta);
  ffrig_lcm::task_start_t start =
      make_task_start(ports_.config.rig, clock_mode_name(cs.clock), task, theta, reference_);
  start.utime = utime_now();
  start.theta_latency_us = theta_latency_us;
  ports_.signer.publish(ports_.control, channel::kTaskStart, start);
  kept_.start = start;  // for repairs: a logger that missed it asks again
  ports_.heartbeat.set_task(task);
  ports_.heartbeat.set_state(state::kRunningTask);

  TaskResult result;
  ffrig_lcm::task_end_t& end = result.end;
  end.task = task;
  end.n_theta = static_cast<int32_t>(theta.size());
  end.theta = to_std(theta);
  end.samples = n;
  std::string reason;  // filled after the loop (allocation)
  std::int64_t sent = 0, closed = 0, overruns = 0, resends = 0, behind_max_ns = 0;
  double sum_e2 = 0.0;
  std::int8_t status = Status::STATUS_COMPLETE;
  std::int64_t stopped_at = -1;
  const std::int64_t plant_timeout = seconds_ns(cs.plant_timeout);
  // A multi-axis plant steps k = 0 only when every axis's u(0) is in, so an axis whose
  // controller comes later (its process still starting, or its theta still on the way from the
  // tuner) holds the others at k = 0. Given up after plant_timeout, the early axis would go on to
  // the next task while the late one starts this one, and the plant, restarted by each, would
  // never step again: k = 0 waits as long as a controller waits for its theta.
  const std::int64_t first_sample_timeout =
      axis_ ? plant_timeout + seconds_ns(cs.theta_timeout) : plant_timeout;
  const std::int64_t resend_after = seconds_ns(cs.resend_after);

  task_ = task;
  stale_y_ = 0;
  got_y_ = false;
  y_ = 0.0;
  in_task_ = true;
  ports_.bus.handle_ready();  // stale answers from an earlier task are counted before the clock
  stale_y_ = 0;
  latency_count_ = 0;
  std::fill(answered_.begin(), answered_.end(), 0);
  begin_counting_allocations();
  std::int64_t t0 = monotonic_ns() + (realtime ? 1'000'000 : 0);
  // A multi-axis rig: every axis's controller on one schedule, the plant's: u(0) goes out at
  // once, and t0 is the moment the plant stepped k = 0 (y(0)'s utime, the same stamp on every
  // axis's bus), on this host's monotonic clock (agreed_t0).
  const bool plant_schedule = realtime && axis_;
  const std::int64_t spin_ns = plant_schedule ? answer_spin_ns_ : 0;
  answers_spun_ = 0;
  if (plant_schedule) t0 = monotonic_ns();
  std::int64_t last_y_ns = t0;
  for (std::int64_t k = 0; k < n; ++k) {
    if (shutdown_requested()) {
      status = Status::STATUS_SHUTDOWN;
      stopped_at = k;
      break;
    }
    // The clock (README, "The realtime clock"): tick k is due at t0 + k Ts on an absolute
    // schedule. A tick whose time has passed (the previous y came late) fires at once, so the
    // loop catches up by itself. In both clocks the loop then waits for y(k) itself, re-sending
    // u(k) while it is missing: the data of a sample never depend on when it arrived, and a
    // realtime session gives lockstep's theta sequence bit for bit. Lateness is only counted.
    if (realtime && !(plant_schedule && k == 0)) sleep_until(t0 + k * Ts_ns_);
    kill_point_.at(task, k);
    k_ = k;
    got_y_ = false;
    const double u = axis_ ? axis_->control() : controller_.control();
    send_input(k, u, false);
    const std::int64_t sent_ns = monotonic_ns();
    sent_ns_[static_cast<std::size_t>(k)] = sent_ns;
    ++sent;
    // A full block goes out while the plant works on u(k): the send is off the round trip.
    if (blocks_.full()) blocks_.send(task);
    const std::int64_t silent_at = sent_ns + (k == 0 ? first_sample_timeout : plant_timeout);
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
      if (now < sent_ns + spin_ns) {
        sched_yield();
        ports_.bus.handle_within(0);
        if (got_y_) ++answers_spun_;
        continue;
      }
      ports_.bus.handle_within(std::min(silent_at, resend_at) - now);
    }
    if (!got_y_) {
      status = shutdown_requested() ? Status::STATUS_SHUTDOWN : Status::STATUS_PLANT_SILENT;
      stopped_at = k;
      break;
    }
    last_y_ns = y_ns_;
    if (plant_schedule && k == 0) t0 = agreed_t0(y_ns_, y_utime_);
    // Late: y(k) came after the next tick was due. Counted and marked, never held.
    const std::int64_t behind = y_ns_ - (t0 + (k + 1) * Ts_ns_);
    const bool late = realtime && behind > 0;
    if (late) {
      ++overruns;
      behind_max_ns = std::max(behind_max_ns, behind);
    }
    if (axis_)
      axis_->measure(y_);
    else
      controller_.measure(y_);
    const ServoSample& s = axis_ ? axis_->last() : controller_.last();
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
    blocks_.add(servo_);
    kept_.samples[static_cast<std::size_t>(k)] = servo_;  // plain fields: a copy, no allocation
    ++closed;
  }
  blocks_.send(task);  // the rest, before the task end
  const std::int64_t t_end = monotonic_ns();
  end.loop_allocations = end_counting_allocations();
  ports_.bus.handle_ready();  // answers that arrived after the last tick still count, as late
  in_task_ = false;

  std::sort(latency_ns_.begin(), latency_ns_.begin() + latency_count_);
  const std::vector<std::int64_t> sorted(latency_ns_.begin(), latency_ns_.begin() + latency_count_);
  end.utime = utime_now();
  end.samples_sent = sent;
  end.samples_closed = closed;
  end.status = status;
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
  if (status == Status::STATUS_PLANT_SILENT)
    reason = fmt::format(
        "stopped at sample {}: no y(k) from the plant on {} for {} s (is ffrig-plant running?{})",
        stopped_at, axis_ ? channel::kStageOutput : channel::kPlantOutput,
        axis_ && stopped_at == 0 ? cs.plant_timeout + cs.theta_timeout : cs.plant_timeout,
        axis_ && stopped_at == 0 ? " Is every axis's ffrig-controller running?" : "");
  else if (status == Status::STATUS_SHUTDOWN)
    reason = fmt::format("stopped at sample {} by a shutdown signal", stopped_at);
  end.usable = reason.empty() ? 1 : 0;
  end.reason = reason;
  result.last_sample_ns = last_y_ns;
  if (status == Status::STATUS_PLANT_SILENT) {
    fmt::print(stderr, "ffrig-controller: task {} {}; no theta will be computed from it\n", task,
               reason);
    ports_.heartbeat.set_last_error(fmt::format("task {} {}", task, reason));
  }
  ports_.heartbeat.set_state(state::kBetweenTasks);
  return result;
}

}  // namespace ffrig::rig
