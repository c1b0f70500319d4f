// ThetaIntake (controller/theta_intake.hpp) on the memq:// bus with a stand-in tuner: an update
// for the wrong task or method is refused by name and the right one applied; the no-theta
// policies decide what follows a silent tuner and a refusal; a frozen session refuses every
// theta; every decision goes on the bus and into the session summary's last task.
#include "theta_intake.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/theta_decision_t.hpp>

#include "controller_parts.hpp"

namespace ffrig::rig {
namespace {

struct IntakeRig : test::PartRig {
  explicit IntakeRig(const LoadedConfig& config)
      : PartRig(config), tuner(lcm, auth, "tuner stand-in"), observer(lcm, auth, "observer") {
    subscribe_inbox();
    observer.on<ffrig_lcm::theta_decision_t>(channel::kThetaDecision,
                                             [this](const auto& d) { decisions.push_back(d); });
    TaskRecord t;  // the task just run, as the node records it before the decisions
    t.task = 0;
    t.theta = {16.0, 1e-5};
    summary.tasks.push_back(t);
  }
  test::StandIn tuner, observer;
  std::vector<ffrig_lcm::theta_decision_t> decisions;
};

const char* kShort = "wait_for = []\ntheta_timeout = 0.1\ntheta_reask_after = 10\n";

TEST(ThetaIntake, AWrongUpdateIsRefusedByNameTheRightOneApplied) {
  IntakeRig r(test::part_config(kShort));
  r.tuner.publish(channel::kTheta, test::theta_update(5, {20.0, 2e-5}));        // another task
  r.tuner.publish(channel::kTheta, test::theta_update(0, {20.0, 2e-5}, "m2"));  // another method
  r.tuner.publish(channel::kTheta, test::theta_update(0, {21.0, 2e-5}));        // the answer
  testing::internal::CaptureStderr();
  EXPECT_EQ(r.intake.await_update({0, -1}, 0), AfterTask::kContinue);
  testing::internal::GetCapturedStderr();
  handle_ready(r.lcm);
  EXPECT_EQ(r.intake.theta(), Eigen::Vector2d(21.0, 2e-5));
  ASSERT_EQ(r.decisions.size(), 3u);
  EXPECT_EQ(r.decisions[0].reason,
            "it was computed from task 5, the controller waits for an update from task 0");
  EXPECT_EQ(r.decisions[1].reason,
            "it was computed with method 'm2', the session tunes with 'prop'");
  EXPECT_EQ(r.decisions[2].accepted, 1);
  EXPECT_EQ(r.decisions[2].theta, (std::vector<double>{21.0, 2e-5}));
  const TaskRecord& t = r.summary.tasks.back();
  ASSERT_EQ(t.decisions.size(), 3u);
  EXPECT_EQ(t.decisions[0].from_task, 5);
  EXPECT_TRUE(t.decisions[2].accepted);
  EXPECT_FALSE(t.decisions[0].latency_ms.has_value());  // only an applied theta has one
  ASSERT_TRUE(t.decisions[2].latency_ms.has_value());
  EXPECT_EQ(*t.decisions[2].latency_ms, static_cast<double>(r.intake.theta_latency_us()) / 1000.0);
  EXPECT_EQ(t.theta_after, (std::vector<double>{21.0, 2e-5}));
  EXPECT_GE(r.intake.theta_latency_us(), 0);
}

TEST(ThetaIntake, NoThetaPoliciesAfterASilentTunerAndARefusal) {
  for (const std::string policy : {"repeat", "stop"}) {
    IntakeRig r(test::part_config(std::string(kShort) + "no_theta = \"" + policy + "\"\n"));
    testing::internal::CaptureStderr();
    const AfterTask after = r.intake.await_update({0, -1}, 0);
    testing::internal::GetCapturedStderr();
    EXPECT_EQ(after, policy == "stop" ? AfterTask::kStop : AfterTask::kContinue) << policy;
    ASSERT_EQ(r.summary.tasks.back().decisions.size(), 1u) << policy;
    EXPECT_EQ(r.summary.tasks.back().decisions[0].from_task, -1);
    EXPECT_EQ(
        r.summary.tasks.back().decisions[0].reason.rfind(
            "no theta from task 0 within 0.1 s on FFRIG_THETA; no-theta policy '" + policy, 0),
        0u)
        << r.summary.tasks.back().decisions[0].reason;
    EXPECT_EQ(r.intake.theta(), Eigen::Vector2d(16.0, 1e-5));
  }
  IntakeRig r(test::part_config(std::string(kShort) + "no_theta = \"wait\"\n"));
  ffrig_lcm::tuner_refusal_t refusal{};
  refusal.task = 0;
  refusal.reason = "too few samples";
  r.tuner.publish(channel::kTunerRefusal, refusal);
  testing::internal::CaptureStderr();
  EXPECT_EQ(r.intake.await_update({0, -1}, 0), AfterTask::kContinue);  // a refusal is an answer
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.summary.tasks.back().decisions.at(0).reason,
            "the tuner refused task 0: too few samples; no-theta policy 'wait' cannot apply to a "
            "refused task: the next task runs with the same theta");
}

TEST(ThetaIntake, AFrozenSessionRefusesEveryThetaOnce) {
  IntakeRig r(test::part_config(std::string(kShort) + "frozen = true\n"));
  r.tuner.publish(channel::kTheta, test::theta_update(0, {20.0, 2e-5}));
  r.tuner.publish(channel::kTheta, test::theta_update(0, {20.0, 2e-5}));  // the same answer again
  testing::internal::CaptureStderr();
  r.intake.refuse_while_frozen(0);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("theta from task 0 again (already decided): ignored"), std::string::npos)
      << err;
  ASSERT_EQ(r.summary.tasks.back().decisions.size(), 1u);
  EXPECT_EQ(r.summary.tasks.back().decisions[0].reason,
            "frozen evaluation ([controller] frozen); theta stays [tuning] theta_init");
  EXPECT_EQ(r.intake.theta(), Eigen::Vector2d(16.0, 1e-5));
}

}  // namespace
}  // namespace ffrig::rig
