// Fuzz target: the bounded decode of every message type the rig receives, on arbitrary bytes
// (each type's walk first checks the fingerprint, so one input reaches the type it names). A
// decoded task start also goes through the assembler, which sizes its buffers by `samples`.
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

#include <cstddef>
#include <cstdint>
#include <string>

#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/task_log.hpp"

namespace {

template <class M>
bool decode(M& m, const std::uint8_t* data, std::size_t size) {
  std::string why;
  return ffrig::rig::decode_bounded(m, data, size, ffrig::rig::MessageBounds{}, "FUZZ", why);
}

template <class M>
void try_decode(const std::uint8_t* data, std::size_t size) {
  M m;
  decode(m, data, size);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try_decode<ffrig_lcm::heartbeat_t>(data, size);
  try_decode<ffrig_lcm::plant_input_t>(data, size);
  try_decode<ffrig_lcm::plant_output_t>(data, size);
  try_decode<ffrig_lcm::stage_output_t>(data, size);
  try_decode<ffrig_lcm::servo_sample_t>(data, size);
  ffrig_lcm::servo_block_t block{};
  if (decode(block, data, size)) {
    // What the logger does with a block: each of its n samples into an assembler.
    ffrig::rig::TaskAssembler a("fuzz");
    for (std::int32_t i = 0; i < block.n; ++i) a.sample(block.samples[i]);
  }
  try_decode<ffrig_lcm::session_end_t>(data, size);
  try_decode<ffrig_lcm::task_end_t>(data, size);
  try_decode<ffrig_lcm::task_file_t>(data, size);
  try_decode<ffrig_lcm::theta_decision_t>(data, size);
  try_decode<ffrig_lcm::theta_update_t>(data, size);
  try_decode<ffrig_lcm::tuner_refusal_t>(data, size);
  ffrig_lcm::task_start_t start{};
  if (decode(start, data, size)) {
    ffrig::rig::TaskAssembler a("fuzz");
    a.start(start);
  }
  return 0;
}
