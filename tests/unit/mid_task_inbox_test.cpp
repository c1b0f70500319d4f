// MidTaskInbox (controller/mid_task_inbox.hpp) on the memq:// bus: between tasks a theta is
// decoded at once and a corrupt one is counted and dropped; while a task runs the first theta
// and the first refusal are kept raw, one slot each, every further one dropped and counted,
// and the kept ones decode after the task, marked with the task they arrived in.
#include "mid_task_inbox.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include "controller_parts.hpp"

namespace ffrig::rig {
namespace {

struct InboxRig : test::PartRig {
  explicit InboxRig(const LoadedConfig& config)
      : PartRig(config), plant(lcm, auth, "plant stand-in"), tuner(lcm, auth, "tuner stand-in") {
    subscribe_c<TaskLoop, &TaskLoop::on_output>(lcm, channel::kPlantOutput, &loop, 1000);
    subscribe_inbox();
    plant.on<ffrig_lcm::plant_input_t>(channel::kPlantInput, [this](const auto& u) {
      if (during_task) during_task(u);
      ffrig_lcm::plant_output_t y{};
      y.task = u.task;
      y.k = u.k;
      plant.publish(channel::kPlantOutput, y);
    });
  }
  test::StandIn plant, tuner;
  std::function<void(const ffrig_lcm::plant_input_t&)> during_task;
};

TEST(MidTaskInbox, BetweenTasksAThetaDecodesAtOnceACorruptOneIsCounted) {
  InboxRig r(test::part_config());
  r.tuner.publish(channel::kTheta, test::theta_update(4, {20.0, 1e-5}));
  r.tuner.publish_bytes(channel::kTheta, {0xde, 0xad, 0xbe, 0xef});
  testing::internal::CaptureStderr();
  handle_ready(r.lcm);
  const std::string err = testing::internal::GetCapturedStderr();
  ASSERT_EQ(r.inbox.thetas().size(), 1u);
  EXPECT_EQ(r.inbox.thetas()[0].task, 4);
  EXPECT_EQ(r.inbox.thetas()[0].theta_next[0], 20.0);
  EXPECT_EQ(r.heartbeat.decode_errors(), 1);
  EXPECT_NE(err.find("ignored"), std::string::npos) << err;
  r.inbox.clear();
  EXPECT_TRUE(r.inbox.thetas().empty());
}

TEST(MidTaskInbox, DuringATaskOneSlotPerChannelTheRestDroppedAndCounted) {
  InboxRig r(test::part_config());
  r.during_task = [&](const ffrig_lcm::plant_input_t& u) {
    if (u.k != 50 || u.resend) return;
    r.tuner.publish(channel::kTheta, test::theta_update(0, {25.0, 1e-5}));  // kept
    r.tuner.publish(channel::kTheta,
                    test::theta_update(0, {26.0, 1e-5}));  // the slot is full: dropped
    ffrig_lcm::tuner_refusal_t refusal{};
    refusal.task = 0;
    refusal.reason = "during the task";
    r.tuner.publish(channel::kTunerRefusal, refusal);  // kept in its own slot
    r.tuner.publish(channel::kTunerRefusal, refusal);  // dropped
  };
  r.loop.run(0, r.config.rig.theta_init, -1);
  EXPECT_TRUE(r.inbox.thetas().empty());  // kept raw until the task is over
  EXPECT_TRUE(r.inbox.refusals().empty());
  r.inbox.decode_kept();
  ASSERT_EQ(r.inbox.thetas().size(), 1u);
  EXPECT_EQ(r.inbox.thetas()[0].theta_next[0], 25.0);
  ASSERT_EQ(r.inbox.refusals().size(), 1u);
  EXPECT_EQ(r.inbox.refusals()[0].reason, "during the task");
  EXPECT_EQ(r.inbox.arrived_during_task(), 0);
  testing::internal::CaptureStderr();
  r.inbox.report_dropped();
  r.inbox.report_dropped();  // said once: the count starts again
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "ffrig-controller: 2 theta/refusal messages arrived during a task and were dropped\n");
}

}  // namespace
}  // namespace ffrig::rig
