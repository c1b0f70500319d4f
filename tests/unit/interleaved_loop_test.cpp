// The fast path's interleaved closed loops (interleaved_loop.hpp): every lane is core's
// run_task of that lane alone, bit for bit.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "ffrig/closed_loop.hpp"
#include "ffrig/instruments.hpp"
#include "ffrig/interleaved_loop.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

TEST(InterleavedLoop, EveryLaneIsRunTaskBitForBit) {
  const RigConfig c = paper_setup();
  constexpr std::size_t kLanes = 3;
  std::vector<std::unique_ptr<FeedbackFeedforwardController>> ctrl;
  std::vector<std::unique_ptr<PlantEmulator>> plant;
  for (std::size_t l = 0; l < kLanes; ++l) {
    ctrl.push_back(
        std::make_unique<FeedbackFeedforwardController>(c.feedback, c.basis, reference_signal(c)));
    plant.push_back(std::make_unique<PlantEmulator>(true_plant(c), c.noise, c.feedback, c.seed));
  }
  const Eigen::VectorXd thetas[kLanes] = {c.theta_init, c.theta0, 0.5 * (c.theta_init + c.theta0)};
  TaskData out[kLanes];
  LoopLane lanes[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l)
    lanes[l] = {ctrl[l].get(), plant[l].get(), &thetas[l], static_cast<std::int64_t>(l + 2),
                10 + l,        &out[l]};
  run_tasks(lanes, kLanes);
  for (std::size_t l = 0; l < kLanes; ++l) {
    const TaskData alone = test::paper_task(c, thetas[l], lanes[l].task, lanes[l].realization);
    EXPECT_EQ(out[l].task, alone.task) << l;
    EXPECT_EQ(out[l].theta, alone.theta) << l;
    EXPECT_TRUE(test::same_bits(out[l].r, alone.r)) << l;
    EXPECT_TRUE(test::same_bits(out[l].u, alone.u)) << l;
    EXPECT_TRUE(test::same_bits(out[l].y, alone.y)) << l;
    EXPECT_TRUE(test::same_bits(out[l].e, alone.e)) << l;
  }
  EXPECT_FALSE(test::same_bits(out[0].y, out[1].y));  // the lanes really are different loops
}

}  // namespace
}  // namespace ffrig
