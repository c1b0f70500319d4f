// ServoBlocks (controller/servo_blocks.hpp) on the memq:// bus: a block carries the samples added
// since the last send and zeros past them (never an earlier block's samples), an empty block is
// not sent, and a block is full at servo_block_t::CAPACITY.
#include "servo_blocks.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/servo_block_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <vector>

#include "../node_unit/memq_bus.hpp"

namespace ffrig::rig {
namespace {

ffrig_lcm::servo_sample_t sample(std::int64_t k) {
  ffrig_lcm::servo_sample_t s{};
  s.task = 7;
  s.k = k;
  s.y = 1e-3 * static_cast<double>(k);
  return s;
}

TEST(ServoBlocks, ABlockHoldsItsOwnSamplesAndZerosPastThem) {
  lcm::LCM lcm("memq://");
  const AuthSettings auth = test::test_auth();
  RigBus bus(lcm, "");
  ServoBlocks blocks(bus, auth);
  test::StandIn logger(lcm, auth, "logger stand-in");
  std::vector<ffrig_lcm::servo_block_t> got;
  logger.on<ffrig_lcm::servo_block_t>(channel::kServoBlock,
                                      [&](const auto& b) { got.push_back(b); });

  blocks.send(7);  // empty: nothing goes out
  std::int64_t k = 0;
  while (!blocks.full()) blocks.add(sample(k++));
  EXPECT_EQ(k, ffrig_lcm::servo_block_t::CAPACITY);
  blocks.send(7);
  EXPECT_FALSE(blocks.full());
  blocks.add(sample(k++));
  blocks.add(sample(k++));
  blocks.send(7);
  handle_ready(lcm);

  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].task, 7);
  EXPECT_EQ(got[0].n, ffrig_lcm::servo_block_t::CAPACITY);
  EXPECT_EQ(got[0].samples[63].k, 63);
  EXPECT_EQ(got[1].n, 2);
  EXPECT_EQ(got[1].samples[0].k, 64);
  EXPECT_EQ(got[1].samples[1].k, 65);
  for (int i = 2; i < ffrig_lcm::servo_block_t::CAPACITY; ++i) {
    EXPECT_EQ(got[1].samples[i].k, 0) << i;  // not the first block's sample i
    EXPECT_EQ(got[1].samples[i].y, 0.0) << i;
  }
}

}  // namespace
}  // namespace ffrig::rig
