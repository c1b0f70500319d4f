// The servo samples on their way to the logger: filled into one servo_block_t (64 samples) and
// sent on FFRIG_SERVO_BLK, so that the logger wakes once per block instead of once per sample.
// The loop's first sends and the repairs' resends go through it. Allocation-free after the
// constructor.
#pragma once

#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>

#include <cstdint>
#include <vector>

#include "controller_ports.hpp"

namespace ffrig::rig {

class ServoBlocks {
 public:
  ServoBlocks(RigBus& bus, const AuthSettings& auth);

  /// Appends a closed sample to the block being filled (no bus traffic).
  void add(const ffrig_lcm::servo_sample_t& s) noexcept { block_.samples[block_.n++] = s; }
  bool full() const noexcept { return block_.n == ffrig_lcm::servo_block_t::CAPACITY; }
  /// Sends the block of `task` on FFRIG_SERVO_BLK if it holds a sample (entries past n zeroed),
  /// then empties it.
  void send(std::int64_t task) noexcept;

 private:
  lcm::LCM& servo_bus_;  // FFRIG_SERVO_BLK goes out here
  // A sender of its own (auth.hpp: sequence numbers per sender): a receiver of two ports sees
  // each sender's messages in order, whatever the order it handles the two sockets in.
  Signer signer_;
  ffrig_lcm::servo_block_t block_{};
  std::vector<std::uint8_t> buffer_;  // its encoding and trailer, sized once
};

}  // namespace ffrig::rig
