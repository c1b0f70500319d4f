// The last task as the controller sent it: its start, its end and its servo samples, kept (in
// memory allocated once) so that the logger's repair requests are answered byte for byte.
#pragma once

#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>

#include <vector>

namespace ffrig::rig {

struct KeptTask {
  ffrig_lcm::task_start_t start{};
  ffrig_lcm::task_end_t end{};
  std::vector<ffrig_lcm::servo_sample_t> samples;  // by k, one per reference sample
};

}  // namespace ffrig::rig
