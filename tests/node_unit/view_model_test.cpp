// ffrig-view's model and listener on memq://: every message verified (a forged one changes
// nothing and is listed as refused), theta per task with the console's digits, e(t) decimated
// into per-pixel min/max envelopes of a fixed size, and every buffer bounded (tasks, events).
#include <gtest/gtest.h>
#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <cmath>

#include "../rig_unit/example_theta_update.hpp"
#include "envelope.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/messages.hpp"
#include "memq_bus.hpp"
#include "view_listener.hpp"
#include "view_model.hpp"

namespace ffrig::view {
namespace {

using nlohmann::json;

TEST(ViewEnvelope, KeepsEachPixelsMinAndMaxInAFixedNumberOfBins) {
  Envelope env(3, 6000, 5e-4);
  ASSERT_EQ(env.bins(), static_cast<std::size_t>(Envelope::kMaxBins));
  // 7.5 samples per bin: bin 0 holds k = 0..7; a spike at k = 5 must be its max.
  for (std::int64_t k = 0; k < 6000; ++k) EXPECT_TRUE(env.add(k, k == 5 ? 1.0 : 1e-3 * k, 0.0));
  EXPECT_EQ(env.e_max(0), 1.0);
  EXPECT_EQ(env.e_min(0), 0.0);
  EXPECT_DOUBLE_EQ(env.e_max(799), 1e-3 * 5999);
  EXPECT_EQ(env.seen(), 6000);
  EXPECT_DOUBLE_EQ(env.max_abs_e(), 5.999);
  EXPECT_FALSE(env.add(6000, 0.0, 0.0));  // outside the task
  EXPECT_FALSE(env.add(-1, 0.0, 0.0));
  EXPECT_FALSE(env.add(1, NAN, 0.0));
  Envelope small(0, 10, 1.0);
  EXPECT_EQ(small.bins(), 10u);  // fewer samples than pixels: one bin each
  EXPECT_EQ(small.bin_time(9), 9.0);
  Envelope huge(0, std::int64_t{1} << 60, 1.0);  // claims: bins stay 800, no overflow
  EXPECT_EQ(huge.bins(), 800u);
  EXPECT_TRUE(huge.add((std::int64_t{1} << 60) - 1, 1.0, 0.0));
  EXPECT_EQ(huge.e_max(799), 1.0);
}

class ViewOnMemq : public ::testing::Test {
 protected:
  lcm::LCM lcm_{"memq://"};
  rig::AuthSettings auth_ = rig::test::test_auth();
  RigConfig config_ = paper_setup();
  ViewModel model_{{22.0, 3e-5}, 0.5};
  ViewListener listener_{lcm_, nullptr, model_, auth_, rig::MessageBounds{}, 1000};
  rig::test::StandIn rig_{lcm_, auth_, "rig stand-in"};

  json state(std::int64_t now_ns = 0) { return json::parse(model_.render(now_ns)); }

  void start_task(std::int64_t task) {
    const auto start = rig::make_task_start(config_, "realtime", task, config_.theta_init,
                                            reference_signal(config_));
    rig_.publish(rig::channel::kTaskStart, start);
    rig::handle_ready(lcm_);
  }
};

TEST_F(ViewOnMemq, ThetaAndItsIntervalWithTheConsolesDigits) {
  start_task(0);
  ffrig_lcm::theta_update_t u = rig::test::theta_update(0, {21.9999988, 2.99923839e-05});
  u.ci95_low = {21.9999988 - 7.4e-5, 2.99923839e-05 - 2.8e-8};
  u.ci95_high = {21.9999988 + 7.4e-5, 2.99923839e-05 + 2.8e-8};
  u.residual_rms = 2.5e-8;
  u.n_warnings = 1;
  u.warnings = {"the bootstrap did not settle"};
  ffrig_lcm::theta_decision_t d{};
  d.task = 0;
  d.for_task = 0;
  d.accepted = 1;
  d.n_theta = 2;
  d.theta = u.theta_next;
  rig_.publish(rig::channel::kTheta, u);
  rig_.publish(rig::channel::kThetaDecision, d);
  rig::handle_ready(lcm_);
  EXPECT_TRUE(model_.urgent());
  const json s = state();
  ASSERT_EQ(s["tasks"].size(), 1u);
  const json& t = s["tasks"][0];
  EXPECT_EQ(t["interval_text"], "[21.9999988 ±7.4e-05, 2.99923839e-05 ±2.8e-08]");
  EXPECT_EQ(t["decision"]["theta_text"], "[21.9999988, 2.99923839e-05]");
  EXPECT_EQ(t["lambda_hat"], 2.5e-8);
  EXPECT_NE(t["line"].get<std::string>().find("applied"), std::string::npos) << t["line"];
  EXPECT_EQ(s["theta0_text"], "[22, 3e-05]");
  ASSERT_EQ(s["events"].size(), 1u);  // the warning, as it came
  EXPECT_EQ(s["events"][0]["kind"], "warning");
  EXPECT_FALSE(model_.urgent());  // rendered
}

TEST_F(ViewOnMemq, ServoBlocksFillTheRunningTasksEnvelopeAndRotateToLast) {
  start_task(0);
  ffrig_lcm::servo_block_t b{};
  b.task = 0;
  b.n = ffrig_lcm::servo_block_t::CAPACITY;
  for (int i = 0; i < b.n; ++i) {
    b.samples[i].task = 0;
    b.samples[i].k = i;
    b.samples[i].e = i == 7 ? -2e-6 : 1e-7;
    b.samples[i].r = 1e-3;
  }
  rig_.publish(rig::channel::kServoBlock, b);
  rig::handle_ready(lcm_);
  EXPECT_EQ(model_.running().seen(), 64);
  json s = state();
  EXPECT_EQ(s["running"]["task"], 0);
  EXPECT_EQ(s["running"]["e_min"][0], static_cast<float>(-2e-6));  // bin 0: k = 0..7
  EXPECT_LE(s["running"]["t"].size(), static_cast<std::size_t>(Envelope::kMaxBins));
  start_task(1);
  s = state();
  EXPECT_EQ(s["running"]["task"], 1);
  EXPECT_EQ(s["last"]["task"], 0);
  EXPECT_EQ(s["last"]["seen"], 64);
}

TEST_F(ViewOnMemq, AForgedMessageChangesNothingAndIsListed) {
  rig::AuthSettings insecure;  // no key: no trailer
  rig::test::StandIn forger(lcm_, insecure, "forger");
  testing::internal::CaptureStderr();
  forger.publish(
      rig::channel::kTaskStart,
      rig::make_task_start(config_, "realtime", 5, config_.theta_init, reference_signal(config_)));
  rig::handle_ready(lcm_);
  testing::internal::GetCapturedStderr();
  const json s = state();
  EXPECT_TRUE(s["tasks"].empty());
  EXPECT_EQ(s["refused_total"], 1);
  ASSERT_EQ(s["events"].size(), 1u);
  EXPECT_NE(s["events"][0]["text"].get<std::string>().find("FFRIG_TASK_START"), std::string::npos)
      << s["events"][0]["text"];
}

TEST_F(ViewOnMemq, AHeartbeatIsAliveThenLateThenGoneUnlessItSaidItWasDone) {
  ffrig_lcm::heartbeat_t h{};
  h.process = "ffrig-logger";
  h.state = "logging";
  h.state_code = ffrig_lcm::heartbeat_t::RUNNING;
  model_.on_heartbeat(h, 0);
  EXPECT_EQ(model_.liveness("logger", 900'000'000), Liveness::kAlive);   // < 2 periods
  EXPECT_EQ(model_.liveness("logger", 2'000'000'000), Liveness::kLate);  // < 6 periods
  EXPECT_EQ(model_.liveness("logger", 3'100'000'000), Liveness::kGone);
  h.process = "ffrig-controller";
  h.state_code = ffrig_lcm::heartbeat_t::SESSION_DONE;
  model_.on_heartbeat(h, 0);
  EXPECT_EQ(model_.liveness("controller", 9'000'000'000), Liveness::kFinished);
  const json s = state(3'100'000'000);
  EXPECT_EQ(s["processes"][1]["name"], "logger");
  EXPECT_EQ(s["processes"][1]["liveness"], "gone");
}

TEST_F(ViewOnMemq, TasksEventsAndProcessesAreBounded) {
  ffrig_lcm::task_end_t end{};
  end.n_theta = 2;
  end.theta = {16.0, 1e-5};
  ffrig_lcm::tuner_refusal_t r{};
  r.reason = std::string(100'000, 'x');  // a long reason is cut for the page
  for (std::int64_t j = 0; j < 2500; ++j) {
    end.task = j;
    model_.on_task_end(end);
    r.task = j;
    model_.on_refusal(r);
  }
  EXPECT_EQ(model_.tasks_kept(), ViewLimits::kMaxTasks);
  EXPECT_EQ(model_.events_kept(), ViewLimits::kMaxEvents);
  ffrig_lcm::heartbeat_t h{};
  for (int i = 0; i < 100; ++i) {
    h.process = "p" + std::to_string(i);
    model_.on_heartbeat(h, 0);
  }
  const json s = state();
  EXPECT_EQ(s["tasks"].front()["task"], 2500 - static_cast<std::int64_t>(ViewLimits::kMaxTasks));
  EXPECT_EQ(s["processes"].size(), ViewLimits::kMaxProcesses);
  EXPECT_EQ(s["events_total"], 2500);
  EXPECT_LE(s["events"][0]["text"].get<std::string>().size(), ViewLimits::kMaxTextBytes + 3);
}

}  // namespace
}  // namespace ffrig::view
