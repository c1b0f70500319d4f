// A task file as ffrig-logger writes it (task start, N servo samples in blocks of 64, task end;
// LCM log format), or with one servo sample an event (as ffrig-import and older loggers wrote),
// built from the rig's own message builders for the paper's config: for the task-log reader's
// tests and the fuzz targets' seed corpus, without a network. The servo data are a made-up
// response (y = r delayed by one sample); the reader does not estimate.
#pragma once

#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/numbered_log.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::rig::testing {

struct ExampleTask {
  ffrig_lcm::task_start_t start{};
  std::vector<ffrig_lcm::servo_sample_t> servo;
  ffrig_lcm::task_end_t end{};
};

inline ExampleTask example_task(const RigConfig& config, std::int64_t task = 0) {
  ExampleTask t;
  const std::vector<double> r = reference_signal(config);
  t.start = make_task_start(config, "lockstep", task, config.theta_init, r);
  for (std::size_t k = 0; k < r.size(); ++k) {
    ffrig_lcm::servo_sample_t s{};
    s.task = task;
    s.k = static_cast<std::int64_t>(k);
    s.r = r[k];
    s.y = k > 0 ? r[k - 1] : 0.0;
    s.e = s.r - s.y;
    s.u = s.u_ff = 1e3 * s.e;
    t.servo.push_back(s);
  }
  t.end.task = task;
  t.end.n_theta = static_cast<std::int32_t>(config.theta_init.size());
  t.end.theta = to_std(config.theta_init);
  t.end.samples = t.end.samples_sent = t.end.samples_closed = static_cast<std::int64_t>(r.size());
  t.end.usable = 1;
  return t;
}

/// How the servo samples are written: blocks of servo_block_t::CAPACITY (the logger's way) or
/// one servo_sample_t an event.
enum class ServoEvents { kBlocks, kSamples };

inline void write_task_file(const std::string& path, const ExampleTask& t,
                            ServoEvents servo = ServoEvents::kSamples) {
  NumberedLog log(path, nullptr);
  auto put = [&](const char* channel, const auto& m) { log.put(channel, m); };
  put(channel::kTaskStart, t.start);
  if (servo == ServoEvents::kSamples) {
    for (const auto& s : t.servo) put(channel::kServo, s);
  } else {
    ffrig_lcm::servo_block_t b{};
    b.task = t.start.task;
    for (std::size_t i = 0; i < t.servo.size(); ++i) {
      b.samples[b.n++] = t.servo[i];
      if (b.n == ffrig_lcm::servo_block_t::CAPACITY || i + 1 == t.servo.size()) {
        put(channel::kServoBlock, b);
        b = ffrig_lcm::servo_block_t{};
        b.task = t.start.task;
      }
    }
  }
  put(channel::kTaskEnd, t.end);
}

}  // namespace ffrig::rig::testing
