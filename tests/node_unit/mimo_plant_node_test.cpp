// MimoPlantNode on memq:// (an instance per axis's bus, as each axis's u has a port of its own):
// the plant steps once every axis's u(k) is in and answers every axis in one FFRIG_STAGE_Y on
// axis 0's bus, each entry the twin MimoPlant's y bit for bit; a lost y (lose_y_at on one axis)
// leaves that axis's entry out and only it; a repeat of one axis's u(k) is answered with that
// axis's entry only (repeated = 1), without a step.
#include "mimo_plant_node.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/stage_output_t.hpp>

#include <array>
#include <vector>

#include "../unit/mimo_setup.hpp"
#include "ffrig/rig/bus.hpp"
#include "memq_bus.hpp"

namespace ffrig::rig {
namespace {

using Stage = ffrig_lcm::stage_output_t;

class MimoPlantOnMemq : public ::testing::Test {
 protected:
  MimoPlantOnMemq() {
    controller_x_.on<Stage>(channel::kStageOutput,
                            [this](const Stage& m) { answers_.push_back(m); });
    // Axis y's bus carries no answers: they all travel on axis 0's.
    controller_y_.on<Stage>(channel::kStageOutput,
                            [this](const Stage&) { ADD_FAILURE() << "an answer on y's bus"; });
  }
  MimoPlant plant() const {
    return MimoPlant(*stage_.model.true_plant, stage_.model.feedback, stage_.noise, stage_.seed);
  }
  std::unique_ptr<MimoPlantNode> node(const PlantSimSettings& ps = {}) {
    return std::make_unique<MimoPlantNode>(
        plant(),
        std::vector<PlantAxisBus>{{"x", &bus_x_, &heartbeat_x_}, {"y", &bus_y_, &heartbeat_y_}}, ps,
        100, auth_, LcmSettings{});
  }
  static ffrig_lcm::plant_input_t input(std::int64_t k, double u, bool resend = false) {
    ffrig_lcm::plant_input_t m{};
    m.task = 2;
    m.k = k;
    m.u = u;
    m.resend = resend ? 1 : 0;
    m.utime = 1000 + k;
    return m;
  }
  /// u(k) of axis x, then of axis y (a repeat: axis y only); returns the answers they got.
  std::vector<Stage> send(std::int64_t k, std::array<double, 2> u, bool only_y = false) {
    answers_.clear();
    if (!only_y) controller_x_.publish(channel::kPlantInput, input(k, u[0]));
    handle_ready(lcm_x_);
    controller_y_.publish(channel::kPlantInput, input(k, u[1], only_y));
    handle_ready(lcm_y_);
    handle_ready(lcm_x_);  // the answer, on axis 0's bus
    handle_ready(lcm_y_);
    return answers_;
  }
  static std::array<double, 2> u_of(std::int64_t k) {
    return {0.5 * static_cast<double>(k % 7) - 1.0, 0.25 * static_cast<double>(k % 5)};
  }

  ffrig::test::HDrive stage_ = ffrig::test::hdrive();
  AuthSettings auth_ = test::test_auth();
  lcm::LCM lcm_x_{"memq://"}, lcm_y_{"memq://"};
  RigBus bus_x_{lcm_x_, ""}, bus_y_{lcm_y_, ""};
  Heartbeat heartbeat_x_{"memq://", "plant", 10.0, auth_},
      heartbeat_y_{"memq://", "plant", 10.0, auth_};
  test::StandIn controller_x_{lcm_x_, auth_, "controller x"};
  test::StandIn controller_y_{lcm_y_, auth_, "controller y"};
  std::vector<Stage> answers_;
};

TEST_F(MimoPlantOnMemq, OneAnswerAStepCarriesEveryAxissY) {
  const auto n = node();
  MimoPlant twin = plant();
  twin.begin_task(2, 0);
  for (std::int64_t k = 0; k < 20; ++k) {
    const auto a = send(k, u_of(k));
    ASSERT_EQ(a.size(), 1u) << k;
    EXPECT_EQ(a[0].task, 2);
    EXPECT_EQ(a[0].k, k);
    EXPECT_EQ(a[0].n_axes, 2);
    EXPECT_EQ(a[0].repeated, 0);
    std::array<double, 2> y{};
    twin.step(u_of(k).data(), y.data());
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(a[0].answered[i], 1) << k;
      EXPECT_EQ(a[0].y[i], y[i]) << k;  // bit for bit
      EXPECT_EQ(a[0].u_utime[i], 1000 + k);
    }
    for (std::size_t i = 2; i < Stage::MAX_AXES; ++i) EXPECT_EQ(a[0].answered[i], 0);
  }
}

TEST_F(MimoPlantOnMemq, ALostYLeavesOnlyItsAxissEntryOut) {
  PlantSimSettings ps;
  ps.lose_y_at = {5};
  ps.fault_axes = {"y"};
  const auto n = node(ps);
  MimoPlant twin = plant();
  twin.begin_task(2, 0);
  testing::internal::CaptureStderr();
  std::array<double, 2> y5{};
  for (std::int64_t k = 0; k <= 5; ++k) {
    const auto a = send(k, u_of(k));
    twin.step(u_of(k).data(), y5.data());
    ASSERT_EQ(a.size(), 1u) << k;
    EXPECT_EQ(a[0].answered[0], 1) << k;
    EXPECT_EQ(a[0].answered[1], k == 5 ? 0 : 1) << k;
  }
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("axis y: fault injected at task 2, k = 5: lost its y(k)"), std::string::npos)
      << err;
  // y's controller asks again: its entry only, the same y(5), the plant not stepped.
  const auto again = send(5, u_of(5), true);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].repeated, 1);
  EXPECT_EQ(again[0].answered[0], 0);
  EXPECT_EQ(again[0].answered[1], 1);
  EXPECT_EQ(again[0].y[1], y5[1]);
  std::array<double, 2> y6{};
  twin.step(u_of(6).data(), y6.data());
  const auto next = send(6, u_of(6));
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].y[0], y6[0]);
  EXPECT_EQ(next[0].y[1], y6[1]);
}

}  // namespace
}  // namespace ffrig::rig
