#include "live_tasks.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>

#include <algorithm>

#include "ffrig/errors.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/message_bounds.hpp"

namespace ffrig::rig {

LiveTasks::LiveTasks(const RigConfig& rig, const ProcessSettings& process, Heartbeat& heartbeat,
                     std::string label)
    : rig_(rig),
      process_(process),
      heartbeat_(heartbeat),
      label_(std::move(label)),
      // A task's first blocks wait at most for the round that takes its start: 16 blocks, as the
      // logger keeps (logger_node.cpp kEarlyBlocks), bound what a tuner that joins mid-task holds.
      held_max_(std::min<std::size_t>(rig_.samples, 16 * ffrig_lcm::servo_block_t::CAPACITY)) {
  held_.reserve(held_max_);
}

void LiveTasks::decode_error(const std::string& what) {
  heartbeat_.count_decode_error();
  fmt::print(stderr, "{}: {}\n", label_, what);
  if (task_) task_->problem(what);
}

void LiveTasks::on_message(const std::string& channel, const void* data, std::size_t size) {
  const MessageBounds& bounds = process_.lcm.bounds;
  last_ns_ = monotonic_ns();
  std::string why;
  if (channel == channel::kServo || channel == channel::kServoBlock) {
    const bool block = channel == channel::kServoBlock;
    if (block ? !decode_bounded(block_, data, size, bounds, channel::kServoBlock, why)
              : !decode_bounded(servo_, data, size, bounds, channel::kServo, why))
      return decode_error(why);
    const std::int32_t n = block ? block_.n : 1;
    for (std::int32_t i = 0; i < n; ++i) {
      const ffrig_lcm::servo_sample_t& s = block ? block_.samples[i] : servo_;
      if (task_ && s.task <= task_->task())  // also after its end: a late sample, or a repair
        task_->sample(s);
      else
        hold(s);
    }
  } else if (channel == channel::kTaskStart) {
    ffrig_lcm::task_start_t m{};
    if (!decode_bounded(m, data, size, bounds, channel::kTaskStart, why)) return decode_error(why);
    if (task_ && !task_->ended())
      outcomes_.push_back(
          {task_->task(), std::nullopt,
           fmt::format("live: task {}: cut off by the start of task {} after {} of {} servo "
                       "samples; no update computed",
                       task_->task(), m.task, task_->samples_seen(), task_->expected_samples()),
           false});
    if (task_ && task_->ended()) finish();
    task_ = std::make_unique<TaskAssembler>("live");
    task_->start(m);
    take_held();
    heartbeat_.set_task(m.task);
    heartbeat_.set_state(state::kAssembling);
  } else if (channel == channel::kTaskEnd) {
    ffrig_lcm::task_end_t m{};
    if (!decode_bounded(m, data, size, bounds, channel::kTaskEnd, why)) return decode_error(why);
    if (task_ && !task_->ended()) {
      task_->end(m);
      end_ns_ = monotonic_ns();
    }
  }
}

void LiveTasks::hold(const ffrig_lcm::servo_sample_t& s) {
  if (held_.size() < held_max_) {
    held_.push_back(s);
    return;
  }
  if (overflow_++ == 0)
    fmt::print(stderr,
               "{}: more than {} servo samples before a task start (task {}, k = {}); the rest "
               "dropped until the next task start\n",
               label_, held_max_, s.task, s.k);
}

void LiveTasks::take_held() {
  long others = 0;
  std::int64_t other_task = -1;
  for (const ffrig_lcm::servo_sample_t& s : held_) {
    if (s.task == task_->task()) {
      task_->sample(s);
    } else {
      ++others;
      other_task = s.task;
    }
  }
  if (others > 0)
    fmt::print(stderr,
               "{}: {} servo samples of task {} came without their task start (before task {}'s); "
               "dropped\n",
               label_, others, other_task, task_->task());
  held_.clear();
  overflow_ = 0;
}

void LiveTasks::finish() {
  Outcome o;
  o.task = task_->task();
  try {
    o.data = task_->take(rig_);
  } catch (const TaskRefused& e) {
    o.task = e.task();
    o.refusal = e.what();
    o.unpaired = true;
  } catch (const Error& e) {
    o.refusal = e.what();
    o.unpaired = true;
  }
  outcomes_.push_back(std::move(o));
  task_.reset();
  heartbeat_.set_state(state::kListening);
}

std::optional<LiveTasks::Outcome> LiveTasks::next() {
  if (task_ && task_->ended() &&
      (task_->samples_seen() >= task_->expected_samples() ||
       monotonic_ns() - end_ns_ > static_cast<std::int64_t>(process_.logger.repair_timeout * 1e9)))
    finish();
  if (task_ && !task_->ended() &&
      monotonic_ns() - last_ns_ >
          static_cast<std::int64_t>(process_.tuner.live_idle_timeout * 1e9)) {
    outcomes_.push_back(
        {task_->task(), std::nullopt,
         fmt::format("live: task {}: no message for {} s after {} of {} servo samples and no "
                     "task end; no update computed",
                     task_->task(), process_.tuner.live_idle_timeout, task_->samples_seen(),
                     task_->expected_samples()),
         false});
    task_.reset();
  }
  if (outcomes_.empty()) return std::nullopt;
  Outcome o = std::move(outcomes_.front());
  outcomes_.pop_front();
  return o;
}

}  // namespace ffrig::rig
