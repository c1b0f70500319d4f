// PlantNode on memq://: each (task, k) steps the plant once and in order. Its y(k) are the
// emulator's for that task (an emulator of its own in the test, fed the same u); a repeat of
// the last u is answered again with the same y and repeated = 1; an old u, a u ahead of the
// plant and a task joined midway are not answered. A u without authentication is refused.
#include "plant_node.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>

#include "ffrig/plant.hpp"
#include "ffrig/rig/bus.hpp"
#include "memq_bus.hpp"
#include "node_on_memq.hpp"

namespace ffrig::rig {
namespace {

class PlantOnMemq : public test::NodeOnMemq {
 protected:
  PlantOnMemq() : NodeOnMemq("plant") {
    controller_.on<ffrig_lcm::plant_output_t>(channel::kPlantOutput,
                                              [this](const auto& y) { answers_.push_back(y); });
  }
  /// Sends u(k) of `task` and delivers everything queued; returns the answers it got.
  std::vector<ffrig_lcm::plant_output_t> send(std::int64_t task, std::int64_t k, double u,
                                              bool resend = false) {
    ffrig_lcm::plant_input_t m{};
    m.task = task;
    m.k = k;
    m.u = u;
    m.resend = resend ? 1 : 0;
    m.utime = 1000 + k;
    answers_.clear();
    controller_.publish(channel::kPlantInput, m);
    handle_ready(lcm_);
    return answers_;
  }
  double u_of(std::int64_t k) const { return 0.5 * static_cast<double>(k % 7) - 1.0; }

  test::StandIn controller_{lcm_, auth_, "controller stand-in"};
  std::vector<ffrig_lcm::plant_output_t> answers_;
};

TEST_F(PlantOnMemq, AnswersEachSampleOnceWithTheEmulatorsY) {
  PlantNode node(config_, lcm_, heartbeat_, auth_);
  PlantEmulator twin(true_plant(config_.rig), config_.rig.noise, config_.rig.feedback,
                     config_.rig.seed, extended_plant(config_.rig));
  twin.begin_task(3, 0);
  for (std::int64_t k = 0; k < 50; ++k) {
    const auto a = send(3, k, u_of(k));
    ASSERT_EQ(a.size(), 1u) << k;
    EXPECT_EQ(a[0].task, 3);
    EXPECT_EQ(a[0].k, k);
    EXPECT_EQ(a[0].u_utime, 1000 + k);
    EXPECT_EQ(a[0].repeated, 0);
    EXPECT_EQ(a[0].y, twin.respond(u_of(k))) << k;  // bit for bit
  }
  EXPECT_EQ(heartbeat_.state().code, ffrig_lcm::heartbeat_t::RUNNING);
}

TEST_F(PlantOnMemq, ARepeatIsAnsweredAgainWithoutAStep) {
  PlantNode node(config_, lcm_, heartbeat_, auth_);
  send(0, 0, 1.0);
  const double y1 = send(0, 1, 2.0).at(0).y;
  const auto again = send(0, 1, 2.0, true);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].repeated, 1);
  EXPECT_EQ(again[0].y, y1);
  // The plant stood still: u(2) gives the emulator's third y, not a fourth.
  PlantEmulator twin(true_plant(config_.rig), config_.rig.noise, config_.rig.feedback,
                     config_.rig.seed, extended_plant(config_.rig));
  twin.begin_task(0, 0);
  twin.respond(1.0);
  twin.respond(2.0);
  EXPECT_EQ(send(0, 2, 3.0).at(0).y, twin.respond(3.0));
}

TEST_F(PlantOnMemq, OldAheadAndMidwayInputsAreNotAnswered) {
  PlantNode node(config_, lcm_, heartbeat_, auth_);
  testing::internal::CaptureStderr();
  EXPECT_TRUE(send(7, 5, 1.0).empty());  // task 7 joined at k = 5
  send(8, 0, 1.0);
  send(8, 1, 1.0);
  send(8, 2, 1.0);
  EXPECT_TRUE(send(8, 0, 1.0).empty());  // old
  EXPECT_TRUE(send(8, 4, 1.0).empty());  // ahead: u(3) was lost
  EXPECT_EQ(send(8, 3, 1.0).size(), 1u);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("the task did not start at k = 0 here"), std::string::npos) << err;
  EXPECT_NE(err.find("the plant does not step backwards"), std::string::npos) << err;
  EXPECT_NE(err.find("ahead of the plant"), std::string::npos) << err;
}

TEST_F(PlantOnMemq, AnUnauthenticatedInputIsRefused) {
  PlantNode node(config_, lcm_, heartbeat_, auth_);
  test::StandIn forger(lcm_, AuthSettings{}, "forger");
  ffrig_lcm::plant_input_t m{};
  m.task = 0;
  testing::internal::CaptureStderr();
  forger.publish(channel::kPlantInput, m);
  handle_ready(lcm_);
  testing::internal::GetCapturedStderr();
  EXPECT_TRUE(answers_.empty());
  EXPECT_EQ(heartbeat_.decode_errors(), 1);  // the refusal is counted in the heartbeat
}

}  // namespace
}  // namespace ffrig::rig
