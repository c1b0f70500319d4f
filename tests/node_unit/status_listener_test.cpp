// ffrig-status's listener on memq://: the session is over when the controller's heartbeat
// carries the state code SESSION_DONE / SESSION_STOPPED / FAILED, whatever its text says; an
// unauthenticated beat changes nothing; --follow's per-task line reports what the bus said.
#include "status_listener.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/messages.hpp"
#include "memq_bus.hpp"

namespace ffrig::rig {
namespace {

using H = ffrig_lcm::heartbeat_t;

ffrig_lcm::heartbeat_t beat(std::int8_t code, const char* text) {
  ffrig_lcm::heartbeat_t m{};
  m.process = "ffrig-controller";
  m.state = text;
  m.state_code = code;
  m.task = -1;
  return m;
}

class StatusFollow : public ::testing::Test {
 protected:
  lcm::LCM lcm_{"memq://"};
  AuthSettings auth_ = test::test_auth();
  RigConfig config_ = paper_setup();
  StatusListener listener_{lcm_, config_, true, true, 1000, auth_};
  test::StandIn controller_{lcm_, auth_, "controller stand-in"};
};

TEST_F(StatusFollow, TheStateCodeEndsTheSessionNotTheText) {
  controller_.publish(heartbeat_channel("controller").c_str(),
                      beat(H::RUNNING, "session done"));  // words only: not over
  handle_ready(lcm_);
  EXPECT_FALSE(listener_.session_over());
  controller_.publish(heartbeat_channel("controller").c_str(), beat(H::SESSION_DONE, "finished"));
  handle_ready(lcm_);
  EXPECT_TRUE(listener_.session_over());
  EXPECT_TRUE(listener_.session_ran());
}

TEST_F(StatusFollow, StoppedIsOverAndRanFailedIsOverButDidNotRun) {
  controller_.publish(heartbeat_channel("controller").c_str(), beat(H::FAILED, "x"));
  handle_ready(lcm_);
  EXPECT_TRUE(listener_.session_over());
  EXPECT_FALSE(listener_.session_ran());

  lcm::LCM other("memq://");
  StatusListener listener(other, config_, true, true, 1000, auth_);
  test::StandIn controller(other, auth_, "controller stand-in");
  controller.publish(heartbeat_channel("controller").c_str(), beat(H::SESSION_STOPPED, "y"));
  handle_ready(other);
  EXPECT_TRUE(listener.session_over());
  EXPECT_TRUE(listener.session_ran());
}

TEST_F(StatusFollow, AnotherProcessSayingDoneDoesNotEndIt) {
  auto m = beat(H::SESSION_DONE, "session done");
  m.process = "ffrig-tuner";
  controller_.publish(heartbeat_channel("tuner").c_str(), m);
  handle_ready(lcm_);
  EXPECT_FALSE(listener_.session_over());
}

TEST_F(StatusFollow, AnUnauthenticatedBeatIsRefused) {
  AuthSettings insecure;  // no key: no trailer
  test::StandIn forger(lcm_, insecure, "forger");
  testing::internal::CaptureStderr();
  forger.publish(heartbeat_channel("controller").c_str(), beat(H::SESSION_DONE, "done"));
  handle_ready(lcm_);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_FALSE(listener_.session_over());
  EXPECT_NE(err.find("FFRIG_HEARTBEAT_CONTROLLER"), std::string::npos) << err;
}

TEST_F(StatusFollow, ATaskLineSaysWhatTheControllerDid) {
  const ffrig_lcm::task_start_t start =
      make_task_start(config_, "lockstep", 4, config_.theta_init, reference_signal(config_));
  ffrig_lcm::task_end_t end{};
  end.task = 4;
  end.n_theta = 2;
  end.theta = start.theta;
  end.error_rms = 2.5e-4;
  end.usable = 1;
  ffrig_lcm::theta_decision_t d{};
  d.task = 4;
  d.for_task = 4;
  d.accepted = 0;
  d.reason = "outside [limits]";
  d.n_theta = 2;
  d.theta = start.theta;
  controller_.publish(channel::kTaskStart, start);
  controller_.publish(channel::kTaskEnd, end);
  testing::internal::CaptureStdout();
  controller_.publish(channel::kThetaDecision, d);
  handle_ready(lcm_);
  const std::string out = testing::internal::GetCapturedStdout();
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["task"], 4);
  EXPECT_EQ(j["theta"], (std::vector<double>{16.0, 1e-5}));
  EXPECT_EQ(j["rms_e"], 2.5e-4);
  EXPECT_EQ(j["controller"], "kept theta: outside [limits]");
  EXPECT_EQ(j["servo_seen"], 0);  // no servo sample was on the bus
}

}  // namespace
}  // namespace ffrig::rig
