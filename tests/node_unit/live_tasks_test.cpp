// ffrig-tuner --live's assembly of a bus's tasks (LiveTasks), fed the messages' payloads as the
// bus hands them over, in the orders a real bus can produce. The servo blocks travel on a port
// of their own and a round of the bus takes the ready per-sample sockets before the control bus,
// so a task's first block can come before its start (seen in `scripts/rig demo --tuner live` on
// the gantry: "task 2: 64 of 3000 servo samples missing (k = 0..63)"); it is kept for its task.
#include "live_tasks.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "../rig_unit/example_task.hpp"
#include "ffrig/rig/channels.hpp"
#include "node_on_memq.hpp"

namespace ffrig::rig {
namespace {

class LiveTasksTest : public test::NodeOnMemq {
 protected:
  LiveTasksTest() : NodeOnMemq("tuner") {
    config_.rig.samples = 2000;
    live_ =
        std::make_unique<LiveTasks>(config_.rig, config_.process, heartbeat_, "ffrig-tuner: live");
  }

  template <class Message>
  void deliver(const char* channel, const Message& m) {
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
    m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    live_->on_message(channel, bytes.data(), bytes.size());
  }
  /// Samples [from, to) of `t` in blocks of up to servo_block_t::CAPACITY, as the controller
  /// sends them.
  void deliver_blocks(const testing::ExampleTask& t, std::size_t from, std::size_t to) {
    ffrig_lcm::servo_block_t b{};
    for (std::size_t k = from; k < to; ++k) {
      b.task = t.servo[k].task;
      b.samples[b.n++] = t.servo[k];
      if (b.n == ffrig_lcm::servo_block_t::CAPACITY || k + 1 == to) {
        deliver(channel::kServoBlock, b);
        b = ffrig_lcm::servo_block_t{};
      }
    }
  }

  std::unique_ptr<LiveTasks> live_;
};

TEST_F(LiveTasksTest, ATasksFirstBlockReadBeforeItsStartIsKeptForIt) {
  const testing::ExampleTask t = testing::example_task(config_.rig, 2);
  deliver_blocks(t, 0, 64);  // read in the round before the one that takes the start
  EXPECT_FALSE(live_->next().has_value());
  deliver(channel::kTaskStart, t.start);
  deliver_blocks(t, 64, t.servo.size());
  deliver(channel::kTaskEnd, t.end);
  const std::optional<LiveTasks::Outcome> o = live_->next();
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->refusal, "");
  ASSERT_TRUE(o->data.has_value());
  EXPECT_EQ(o->task, 2);
  ASSERT_EQ(o->data->y.size(), t.servo.size());
  for (std::size_t k = 0; k < t.servo.size(); ++k) {
    EXPECT_EQ(o->data->y[k], t.servo[k].y) << "k = " << k;
    EXPECT_EQ(o->data->e[k], t.servo[k].e) << "k = " << k;
  }
}

TEST_F(LiveTasksTest, TheNextTasksBlockWhileATaskAwaitsRepairsGoesToTheNextTask) {
  const testing::ExampleTask first = testing::example_task(config_.rig, 0);
  const testing::ExampleTask second = testing::example_task(config_.rig, 1);
  deliver(channel::kTaskStart, first.start);
  deliver_blocks(first, 0, 1000);  // k = 1000.. lost: the first task waits for the repairs
  deliver(channel::kTaskEnd, first.end);
  EXPECT_FALSE(live_->next().has_value());
  deliver_blocks(second, 0, 64);  // the next task's first block, before its start
  deliver(channel::kTaskStart, second.start);
  std::optional<LiveTasks::Outcome> o = live_->next();
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->task, 0);
  EXPECT_NE(o->refusal.find("1000 of 2000"), std::string::npos) << o->refusal;
  deliver_blocks(second, 64, second.servo.size());
  deliver(channel::kTaskEnd, second.end);
  o = live_->next();
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->task, 1);
  EXPECT_EQ(o->refusal, "");
  ASSERT_TRUE(o->data.has_value());
  EXPECT_EQ(o->data->y.size(), second.servo.size());
}

TEST_F(LiveTasksTest, SamplesNoStartClaimsAreDroppedAndNamed) {
  const testing::ExampleTask joined = testing::example_task(config_.rig, 4);
  const testing::ExampleTask next = testing::example_task(config_.rig, 5);
  ::testing::internal::CaptureStderr();
  deliver_blocks(joined, 1920, joined.servo.size());  // a tuner started in the middle of task 4
  deliver(channel::kTaskEnd, joined.end);
  deliver(channel::kTaskStart, next.start);
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(printed.find("ffrig-tuner: live: 80 servo samples of task 4 came without their task "
                         "start (before task 5's); dropped"),
            std::string::npos)
      << printed;
  deliver_blocks(next, 0, next.servo.size());
  deliver(channel::kTaskEnd, next.end);
  const std::optional<LiveTasks::Outcome> o = live_->next();
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->task, 5);
  EXPECT_EQ(o->refusal, "");  // none of task 4's samples went into it
}

TEST_F(LiveTasksTest, WhatIsHeldBeforeAStartIsBoundedAndTheRestNamed) {
  // The bound is the logger's: 16 blocks (1024 samples). A flood of samples without a start
  // costs no more memory than that.
  const testing::ExampleTask t = testing::example_task(config_.rig, 7);
  ::testing::internal::CaptureStderr();
  deliver_blocks(t, 0, 1024 + 64);  // 64 more than fit
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(printed.find("more than 1024 servo samples before a task start (task 7, k = 1024); "
                         "the rest dropped until the next task start"),
            std::string::npos)
      << printed;
  deliver(channel::kTaskStart, t.start);  // the 1024 held are task 7's
  deliver_blocks(t, 1024, t.servo.size());
  deliver(channel::kTaskEnd, t.end);
  const std::optional<LiveTasks::Outcome> o = live_->next();
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->refusal, "");
  ASSERT_TRUE(o->data.has_value());
  EXPECT_EQ(o->data->y.size(), t.servo.size());
}

}  // namespace
}  // namespace ffrig::rig
