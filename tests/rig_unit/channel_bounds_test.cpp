// Each channel's bound (channel_bounds.hpp) is its type's largest encoding under [lcm] max_*
// plus the trailer: a message filled to every bound encodes to exactly that size (and passes the
// bounded walk), one more element does not fit it.
#include "ffrig/rig/channel_bounds.hpp"

#include <gtest/gtest.h>

#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>

#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {
namespace {

// Small bounds, so that the filled messages are small.
MessageBounds small() {
  MessageBounds b;
  b.max_n_theta = 3;
  b.max_basis_length = 5;
  b.max_string_bytes = 300;
  b.max_warnings = 2;
  return b;
}
std::string longest(const MessageBounds& b) {
  return std::string(static_cast<std::size_t>(b.max_string_bytes - 1), 's');  // + its NUL
}

template <class M>
std::vector<std::uint8_t> encode(const M& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_GE(m.encode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  return buf;
}

TEST(ChannelBounds, ThetaUpdateFilledToEveryBoundIsTheMaximum) {
  const MessageBounds b = small();
  const auto n = static_cast<std::size_t>(b.max_n_theta);
  ffrig_lcm::theta_update_t m{};
  m.method = m.source = longest(b);
  m.n_theta = static_cast<std::int32_t>(n);
  m.theta_prev = m.theta_next = m.delta = m.std = m.ci95_low = m.ci95_high =
      std::vector<double>(n, 1.0);
  m.covariance.assign(n, std::vector<double>(n, 0.5));
  m.n_warnings = static_cast<std::int32_t>(b.max_warnings);
  m.warnings.assign(static_cast<std::size_t>(b.max_warnings), longest(b));
  const auto bytes = encode(m);
  EXPECT_EQ(bytes.size(), max_encoded_size<ffrig_lcm::theta_update_t>(b));
  EXPECT_EQ(bounds_problem<ffrig_lcm::theta_update_t>(bytes.data(), bytes.size(), b, "T"), "");
  ChannelBounds table = channel_bounds(b);
  EXPECT_EQ(channel_max_bytes(table, channel::kTheta), bytes.size() + kTrailerBytes);
}

TEST(ChannelBounds, TaskStartFilledToEveryBoundIsTheMaximum) {
  const MessageBounds b = small();
  const auto n = static_cast<std::size_t>(b.max_n_theta);
  ffrig_lcm::task_start_t m{};
  m.clock_mode = m.method = m.reference = longest(b);
  m.n_theta = static_cast<std::int32_t>(n);
  m.theta_names.assign(n, longest(b));
  m.theta.assign(n, 1.0);
  m.basis_length = static_cast<std::int32_t>(b.max_basis_length);
  m.basis.assign(n, std::vector<double>(static_cast<std::size_t>(b.max_basis_length), 2.0));
  const auto bytes = encode(m);
  EXPECT_EQ(bytes.size(), max_encoded_size<ffrig_lcm::task_start_t>(b));
  EXPECT_EQ(bounds_problem<ffrig_lcm::task_start_t>(bytes.data(), bytes.size(), b, "T"), "");
}

TEST(ChannelBounds, HeartbeatFilledToEveryBoundIsTheMaximum) {
  const MessageBounds b = small();
  ffrig_lcm::heartbeat_t m{};
  m.process = m.state = m.last_error = longest(b);
  const auto bytes = encode(m);
  EXPECT_EQ(bytes.size(), max_encoded_size<ffrig_lcm::heartbeat_t>(b));
}

TEST(ChannelBounds, EveryChannelHasASizeAndThePerSampleOnesAreTheirFixedSize) {
  const ChannelBounds table = channel_bounds(MessageBounds{});
  for (const ChannelBound& c : table) {
    EXPECT_LT(c.max_bytes, std::size_t{4} << 20) << c.channel << " has no size of its own";
    EXPECT_GT(c.max_bytes, kTrailerBytes) << c.channel;
  }
  EXPECT_EQ(channel_max_bytes(table, channel::kPlantInput),
            static_cast<std::size_t>(ffrig_lcm::plant_input_t{}.getEncodedSize()) + kTrailerBytes);
  EXPECT_EQ(channel_max_bytes(table, channel::kServoBlock),
            static_cast<std::size_t>(ffrig_lcm::servo_block_t{}.getEncodedSize()) + kTrailerBytes);
  // A name the rig does not use: the largest bound (task_start_t's basis, 64 x 4096 doubles).
  std::size_t largest = 0;
  for (const ChannelBound& c : table) largest = std::max(largest, c.max_bytes);
  EXPECT_EQ(channel_max_bytes(table, "SOMETHING_ELSE"), largest);
  EXPECT_EQ(largest, channel_max_bytes(table, channel::kTaskStart));
}

TEST(ChannelBounds, HugeConfiguredBoundsStopAtLcmsOwnLimit) {
  MessageBounds b;
  b.max_warnings = 1 << 16;
  b.max_string_bytes = 1 << 24;
  EXPECT_EQ(channel_max_bytes(channel_bounds(b), channel::kTheta), kLcmMaxMessageBytes);
}

}  // namespace
}  // namespace ffrig::rig
