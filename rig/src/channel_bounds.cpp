#include "ffrig/rig/channel_bounds.hpp"

#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/session_end_t.hpp>
#include <ffrig_lcm/stage_output_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <algorithm>
#include <cstring>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {
namespace {

// repair_request_t is decoded by repair.cpp with its own fixed limit (channel::kMaxRepairRanges):
// fingerprint, utime, task, need_start, n_ranges, then first[] and last[].
constexpr std::size_t kRepairRequestMax = 8 + 8 + 8 + 1 + 4 + 2 * 8 * channel::kMaxRepairRanges;

std::size_t type_max(const char* type, const MessageBounds& b) {
  using namespace ffrig_lcm;
  const auto is = [type](const char* name) { return std::strcmp(type, name) == 0; };
  if (is("heartbeat_t")) return max_encoded_size<heartbeat_t>(b);
  if (is("plant_input_t")) return max_encoded_size<plant_input_t>(b);
  if (is("plant_output_t")) return max_encoded_size<plant_output_t>(b);
  if (is("servo_block_t")) return max_encoded_size<servo_block_t>(b);
  if (is("servo_sample_t")) return max_encoded_size<servo_sample_t>(b);
  if (is("session_end_t")) return max_encoded_size<session_end_t>(b);
  if (is("stage_output_t")) return max_encoded_size<stage_output_t>(b);
  if (is("task_end_t")) return max_encoded_size<task_end_t>(b);
  if (is("task_file_t")) return max_encoded_size<task_file_t>(b);
  if (is("task_start_t")) return max_encoded_size<task_start_t>(b);
  if (is("theta_decision_t")) return max_encoded_size<theta_decision_t>(b);
  if (is("theta_update_t")) return max_encoded_size<theta_update_t>(b);
  if (is("tuner_refusal_t")) return max_encoded_size<tuner_refusal_t>(b);
  if (is("repair_request_t")) return kRepairRequestMax;
  return kLcmMaxMessageBytes;  // a type without a size here: LCM's own limit (a test forbids it)
}

}  // namespace

ChannelBounds channel_bounds(const MessageBounds& bounds) {
  ChannelBounds table{};
  for (std::size_t i = 0; i < kChannels.size(); ++i) {
    const ChannelInfo& c = kChannels[i];
    // The trailer is allowed on every channel, signed bus or not: 64 bytes of slack on an
    // insecure bus cost nothing, and one table serves both.
    const std::size_t bytes =
        std::min(type_max(c.type, bounds) + kTrailerBytes, kLcmMaxMessageBytes);
    table[i] = {c.name, bytes, c.port_offset};
  }
  return table;
}

std::size_t channel_max_bytes(const ChannelBounds& table, const char* channel) {
  std::size_t largest = 0;
  for (const ChannelBound& b : table) {
    if (std::strcmp(b.channel, channel) == 0) return b.max_bytes;
    largest = std::max(largest, b.max_bytes);
  }
  return largest;
}

}  // namespace ffrig::rig
