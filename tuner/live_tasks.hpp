// ffrig-tuner --live's assembly of one bus's tasks from the messages on it: the task start, the
// servo samples (single, and in blocks on their own port), the task end. A task is done once
// its end has come and every sample is in, or once [logger] repair_timeout has passed since its
// end (the samples the network lost come back as the controller's answers to the logger's
// repairs within that time). Samples of a later task than the one held are kept until its start
// comes: the blocks travel on a port of their own, and a round of the bus (RigBus::handle_within)
// takes the ready per-sample sockets before the control bus, so a task's first block can be read
// before its start. A task cut off by the next task's start, or silent for [tuner]
// live_idle_timeout before its end, is given up by name. The one-axis tuner assembles one bus;
// a multi-axis tuner one per axis's bus (each axis's task j is part of task j of the session).
#pragma once

#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {

class LiveTasks {
 public:
  /// What came of a task: its data, or why it cannot be used (`unpaired`: the assembled task
  /// was refused, so an m2 pair it would have completed is broken).
  struct Outcome {
    std::int64_t task = -1;
    std::optional<TaskData> data;
    std::string refusal;
    bool unpaired = false;
  };

  /// `rig`: what the bus's tasks run (N, the basis; a multi-axis stage: the axis's one-axis
  /// view); `process`: the bounds and timeouts; `label` heads what it prints ("ffrig-tuner:
  /// live" or "ffrig-tuner: axis y: live").
  LiveTasks(const RigConfig& rig, const ProcessSettings& process, Heartbeat& heartbeat,
            std::string label);

  /// An accepted message's payload (the LCM encoding, trailer cut off) on `channel`: the task
  /// channels only. One that does not decode is counted and named, and spoils its task.
  void on_message(const std::string& channel, const void* data, std::size_t size);
  /// The next outcome, if one is due (a finished task, or one given up); call after each round
  /// of the bus.
  std::optional<Outcome> next();

 private:
  void decode_error(const std::string& what);
  void finish();
  /// A sample of no task held yet, or of a later one: kept for its task start (bounded).
  void hold(const ffrig_lcm::servo_sample_t& s);
  /// Gives the new task the samples held for it and names the others, which no start claimed.
  void take_held();

  const RigConfig& rig_;
  const ProcessSettings& process_;
  Heartbeat& heartbeat_;
  std::string label_;
  std::unique_ptr<TaskAssembler> task_;
  std::int64_t last_ns_ = 0;
  std::int64_t end_ns_ = 0;  // when the task's end came
  ffrig_lcm::servo_sample_t servo_{};
  ffrig_lcm::servo_block_t block_{};
  std::size_t held_max_;                         // the bound (the constructor says why)
  std::vector<ffrig_lcm::servo_sample_t> held_;  // reserved once
  long overflow_ = 0;                            // samples beyond it, dropped
  std::deque<Outcome> outcomes_;
};

}  // namespace ffrig::rig
