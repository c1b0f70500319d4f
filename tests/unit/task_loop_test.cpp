// TaskLoop (controller/task_loop.hpp) on the memq:// bus with a stand-in plant: a task closes
// every sample, keeps its start and samples for repairs and sends them in blocks; a plant that
// stops answering at a chosen sample stops the task there, named, unusable for tuning.
#include "task_loop.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/servo_block_t.hpp>

#include "controller_parts.hpp"

namespace ffrig::rig {
namespace {

// The controller's parts and a plant that answers u(k) with y(k) = 0 up to `answer_until`.
struct LoopRig : test::PartRig {
  explicit LoopRig(const LoadedConfig& config, std::int64_t answer_until = -1)
      : PartRig(config), plant(lcm, auth, "plant stand-in"), logger(lcm, auth, "logger stand-in") {
    subscribe_c<TaskLoop, &TaskLoop::on_output>(lcm, channel::kPlantOutput, &loop, 1000);
    plant.on<ffrig_lcm::plant_input_t>(channel::kPlantInput, [this, answer_until](const auto& u) {
      if (answer_until >= 0 && u.k >= answer_until) return;
      ffrig_lcm::plant_output_t y{};
      y.task = u.task;
      y.k = u.k;
      plant.publish(channel::kPlantOutput, y);
    });
    logger.on<ffrig_lcm::servo_block_t>(channel::kServoBlock, [this](const auto& b) {
      for (int i = 0; i < b.n; ++i) logged_k.push_back(b.samples[i].k);
    });
    loop.warm_up();
  }
  test::StandIn plant, logger;
  std::vector<std::int64_t> logged_k;
};

TEST(TaskLoop, ATaskClosesEverySampleKeepsItAndSendsItInBlocks) {
  // The stand-in answers every u(k) at once, so no re-send is due; the default resend_after
  // (20 ms) is wall time, which a loaded machine can spend between a publish and its dispatch:
  // a wait that long here would be the machine's, not the loop's.
  LoopRig r(test::part_config("wait_for = []\nresend_after = 30\nplant_timeout = 60\n"));
  const Eigen::VectorXd theta = r.config.rig.theta_init;
  EXPECT_FALSE(r.loop.in_task());
  const TaskResult result = r.loop.run(3, theta, 1234);
  handle_ready(r.lcm);
  const auto n = static_cast<std::int64_t>(r.loop.samples());
  EXPECT_EQ(n, 2000);
  EXPECT_EQ(result.end.task, 3);
  EXPECT_EQ(result.end.status, 0);
  EXPECT_EQ(result.end.usable, 1);
  EXPECT_EQ(result.end.reason, "");
  EXPECT_EQ(result.end.samples_sent, n);
  EXPECT_EQ(result.end.samples_closed, n);
  EXPECT_EQ(result.end.resends, 0);
  EXPECT_EQ(result.end.theta, (std::vector<double>(theta.data(), theta.data() + theta.size())));
  EXPECT_GE(result.end.latency_max_us, result.end.latency_p50_us);
  EXPECT_FALSE(r.loop.in_task());
  EXPECT_EQ(r.loop.task(), 3);
  EXPECT_EQ(r.kept.start.task, 3);
  EXPECT_EQ(r.kept.start.theta_latency_us, 1234);
  ASSERT_EQ(r.kept.samples.size(), static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k) {
    EXPECT_EQ(r.kept.samples[static_cast<std::size_t>(k)].k, k);
    EXPECT_EQ(r.kept.samples[static_cast<std::size_t>(k)].task, 3);
  }
  ASSERT_EQ(r.logged_k.size(), static_cast<std::size_t>(n));  // 31 full blocks and the rest
  for (std::int64_t k = 0; k < n; ++k) EXPECT_EQ(r.logged_k[static_cast<std::size_t>(k)], k);
}

TEST(TaskLoop, APlantThatFallsSilentStopsTheTaskAtThatSample) {
  LoopRig r(test::part_config("wait_for = []\nplant_timeout = 0.2\nresend_after = 0.05\n"), 120);
  testing::internal::CaptureStderr();
  const TaskResult result = r.loop.run(0, r.config.rig.theta_init, -1);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(result.end.status, 1);  // plant silent
  EXPECT_EQ(result.end.usable, 0);
  EXPECT_EQ(result.end.samples_sent, 121);
  EXPECT_EQ(result.end.samples_closed, 120);
  EXPECT_GE(result.end.resends, 1);
  EXPECT_EQ(result.end.reason.rfind("stopped at sample 120: no y(k) from the plant on "
                                    "FFRIG_PLANT_Y for 0.2 s",
                                    0),
            0u)
      << result.end.reason;
  EXPECT_NE(err.find("task 0 stopped at sample 120"), std::string::npos) << err;
}

}  // namespace
}  // namespace ffrig::rig
