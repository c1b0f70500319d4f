#include "servo_blocks.hpp"

#include "ffrig/rig/clocks.hpp"

namespace ffrig::rig {

ServoBlocks::ServoBlocks(RigBus& bus, const AuthSettings& auth)
    : servo_bus_(bus.sender(channel::kServoBlock)),
      signer_(auth),
      buffer_(static_cast<std::size_t>(block_.getEncodedSize()) + kTrailerBytes) {}

void ServoBlocks::send(std::int64_t task) noexcept {
  if (block_.n == 0) return;
  for (std::int32_t i = block_.n; i < ffrig_lcm::servo_block_t::CAPACITY; ++i)
    block_.samples[i] = ffrig_lcm::servo_sample_t{};
  block_.utime = utime_now();
  block_.task = task;
  const int n = block_.encode(buffer_.data(), 0, static_cast<int>(buffer_.size()));
  if (n > 0)
    signer_.publish_encoded(servo_bus_, channel::kServoBlock, buffer_.data(),
                            static_cast<std::size_t>(n), buffer_.size());
  block_.n = 0;
}

}  // namespace ffrig::rig
