// ControllerNode's decisions on the memq:// bus, with stand-ins for the plant and the tuner: which
// theta it applies, which update it refuses and why, what each no-theta policy does, and what
// happens to a theta or refusal that arrives while a task runs. Expected values come from the
// scripts the stand-ins follow, not from the controller.
#include "controller_node.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/session_end_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>

#include "ffrig/rig/bus.hpp"
#include "memq_bus.hpp"

namespace ffrig::rig {
namespace {

using test::StandIn;

// The paper's setup at half length, two tasks, no processes to wait for, short timeouts.
LoadedConfig session_config(const std::string& controller_lines, std::int64_t tasks = 2) {
  LoadedConfig c;
  c.path = "node-test.toml";
  c.rig = paper_setup();
  c.rig.samples = 3000;
  c.rig.tasks = tasks;
  c.process = parse_process_settings(
      "[controller]\nwait_for = []\ntheta_timeout = 0.25\ntheta_reask_after = 0.1\n" +
          controller_lines,
      c.path);
  return c;
}

// theta_init of the paper's setup: [16, 1e-5].
const std::vector<double> kThetaInit{16.0, 1e-5};

ffrig_lcm::theta_update_t update(std::int64_t task, const std::vector<double>& prev,
                                 const std::vector<double>& next, const std::string& method) {
  ffrig_lcm::theta_update_t u{};
  u.task = task;
  u.second_task = -1;
  u.method = method;
  u.source = "node test";
  u.n_theta = 2;
  u.theta_prev = prev;
  u.theta_next = next;
  u.delta = {next[0] - prev[0], next[1] - prev[1]};
  u.covariance = {{1e-2, 0.0}, {0.0, 1e-14}};
  u.std = {0.1, 1e-7};
  u.ci95_low = next;
  u.ci95_high = next;
  u.samples = 3000;
  u.bootstrap_steps = 1;
  return u;
}

// One session: the node, a plant that answers every u(k) with y(k) = 0, a tuner that answers
// task ends by a script, and an observer of what the controller publishes.
class ControllerSession {
 public:
  explicit ControllerSession(const LoadedConfig& config)
      : config_(config),
        auth_(test::test_auth()),
        heartbeat_("memq://", "controller", 10.0, auth_),
        plant_(lcm_, auth_, "plant stand-in"),
        tuner_(lcm_, auth_, "tuner stand-in"),
        observer_(lcm_, auth_, "observer") {
    // One file per process: ctest runs the tests of this binary in parallel processes.
    summary_ = testing::TempDir() + "ffrig-node-summary-" + std::to_string(::getpid()) + ".json";
    std::remove(summary_.c_str());
    config_.process.controller.summary = summary_;
    plant_.on<ffrig_lcm::plant_input_t>(channel::kPlantInput, [this](const auto& u) {
      if (during_task) during_task(u);
      ffrig_lcm::plant_output_t y{};
      y.task = u.task;
      y.k = u.k;
      y.u_utime = u.utime;
      y.y = 0.0;
      plant_.publish(channel::kPlantOutput, y);
    });
    tuner_.on<ffrig_lcm::task_end_t>(channel::kTaskEnd, [this](const auto& end) {
      ends.push_back(end);
      const int nth = ++ends_of_[end.task];
      if (tuner_script) tuner_script(end, nth);
    });
    // The plant's signer sizes its buffer on its first message: here, not in the first task's
    // loop (the stand-in runs on the controller's thread, so its allocations would count).
    ffrig_lcm::plant_output_t warm_up{};
    warm_up.task = -1;
    plant_.publish(channel::kPlantOutput, warm_up);
    observer_.on<ffrig_lcm::theta_decision_t>(channel::kThetaDecision,
                                              [this](const auto& d) { decisions.push_back(d); });
    observer_.on<ffrig_lcm::task_start_t>(channel::kTaskStart,
                                          [this](const auto& s) { starts.push_back(s); });
    observer_.on<ffrig_lcm::session_end_t>(channel::kSessionEnd,
                                           [this](const auto& e) { session_ends.push_back(e); });
  }

  ~ControllerSession() { std::remove(summary_.c_str()); }

  /// The session; then the messages still queued (the last decision) reach the stand-ins.
  int run() {
    ControllerNode node(config_, lcm_, heartbeat_, auth_);
    const int code = node.run();
    handle_ready(lcm_);
    return code;
  }

  void send_theta(const ffrig_lcm::theta_update_t& u) { tuner_.publish(channel::kTheta, u); }
  void refuse(std::int64_t task, const std::string& reason) {
    ffrig_lcm::tuner_refusal_t r{};
    r.task = task;
    r.source = "node test";
    r.reason = reason;
    tuner_.publish(channel::kTunerRefusal, r);
  }
  nlohmann::json summary() const {
    std::ifstream in(summary_);
    return nlohmann::json::parse(in);
  }
  const Heartbeat& heartbeat() const { return heartbeat_; }
  std::int64_t refused_by_stand_ins() const {
    return plant_.refused() + tuner_.refused() + observer_.refused();
  }

  std::function<void(const ffrig_lcm::task_end_t&, int)> tuner_script;
  std::function<void(const ffrig_lcm::plant_input_t&)> during_task;
  std::vector<ffrig_lcm::theta_decision_t> decisions;
  std::vector<ffrig_lcm::task_start_t> starts;
  std::vector<ffrig_lcm::task_end_t> ends;
  std::vector<ffrig_lcm::session_end_t> session_ends;

 private:
  lcm::LCM lcm_{"memq://"};
  LoadedConfig config_;
  AuthSettings auth_;
  Heartbeat heartbeat_;
  StandIn plant_, tuner_, observer_;
  std::map<std::int64_t, int> ends_of_;
  std::string summary_;
};

TEST(ControllerNode, AppliesTheUpdateOfTheTaskJustRun) {
  ControllerSession s(session_config(""));
  const std::vector<double> next{20.0, 2e-5};
  s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
    if (end.task == 0 && nth == 1) s.send_theta(update(0, kThetaInit, next, "prop"));
    if (end.task == 1 && nth == 1) s.send_theta(update(1, next, {21.0, 2.5e-5}, "prop"));
  };
  EXPECT_EQ(s.run(), 0);
  ASSERT_EQ(s.starts.size(), 2u);
  EXPECT_EQ(s.starts[0].theta, kThetaInit);
  EXPECT_EQ(s.starts[1].theta, next);  // task 1 ran with the applied theta, bit for bit
  ASSERT_EQ(s.decisions.size(), 2u);
  EXPECT_EQ(s.decisions[0].accepted, 1);
  EXPECT_EQ(s.decisions[0].task, 0);
  EXPECT_EQ(s.decisions[0].for_task, 0);
  EXPECT_EQ(s.decisions[0].theta, next);
  EXPECT_EQ(s.decisions[1].theta, (std::vector<double>{21.0, 2.5e-5}));
  ASSERT_EQ(s.ends.size(), 2u);
  for (const auto& e : s.ends) {
    EXPECT_EQ(e.samples_closed, 3000);
    EXPECT_EQ(e.status, 0);
    // No loop-allocation check here: the heap count covers malloc, and memq:// (this test's
    // seam) copies every message onto the heap, as do the stand-in plant's handlers on this
    // thread. The zero contract is checked over the real UDP provider by
    // integration.loop_allocations_counted, and for the loop objects by allocation_test.cpp.
  }
  const auto j = s.summary();
  EXPECT_EQ(j["updates_applied"], 2);
  EXPECT_EQ(j["updates_refused"], 0);
  EXPECT_EQ(j["final_theta"], (std::vector<double>{21.0, 2.5e-5}));
  EXPECT_EQ(s.heartbeat().state().code, ffrig_lcm::heartbeat_t::SESSION_DONE);
  EXPECT_EQ(s.refused_by_stand_ins(), 0);
}

TEST(ControllerNode, RefusesWrongUpdatesByNameAndTakesTheRightOne) {
  ControllerSession s(session_config("", 1));
  const std::vector<double> next{20.0, 2e-5};
  s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
    if (nth != 1) return;
    s.send_theta(update(end.task + 5, kThetaInit, {30.0, 3e-5}, "prop"));  // another task
    s.send_theta(update(end.task, kThetaInit, {31.0, 3e-5}, "m1"));        // another method
    s.send_theta(update(end.task, {17.0, 1e-5}, {32.0, 3e-5}, "prop"));    // another theta_prev
    s.send_theta(update(end.task, kThetaInit, next, "prop"));
  };
  EXPECT_EQ(s.run(), 0);
  ASSERT_EQ(s.decisions.size(), 4u);
  EXPECT_EQ(s.decisions[0].accepted, 0);
  EXPECT_EQ(s.decisions[0].task, 5);
  EXPECT_EQ(s.decisions[0].reason,
            "it was computed from task 5, the controller waits for an update from task 0");
  EXPECT_EQ(s.decisions[1].reason,
            "it was computed with method 'm1', the session tunes with 'prop'");
  EXPECT_EQ(s.decisions[2].reason,
            "its theta_prev [17, 1.0000000000000001e-05] is not the theta "
            "[16, 1.0000000000000001e-05] the task ran with");  // theta printed to round trip
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.decisions[i].theta, kThetaInit) << i;  // theta stays
  EXPECT_EQ(s.decisions[3].accepted, 1);
  EXPECT_EQ(s.decisions[3].theta, next);
  const auto j = s.summary();
  EXPECT_EQ(j["updates_applied"], 1);
  EXPECT_EQ(j["updates_refused"], 3);
}

TEST(ControllerNode, AThetaTheGuardRefusesKeepsTheWaitAndThenTheTheta) {
  ControllerSession s(session_config("no_theta = \"stop\"\n"));
  s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
    if (end.task == 0 && nth == 1) s.send_theta(update(0, kThetaInit, {-1.0, 1e-5}, "prop"));
  };
  // A guard refusal is an answer of sorts: the next task runs with the same theta even under
  // the 'stop' policy (the tuner answered; a better one will not come).
  EXPECT_EQ(s.run(), 4);  // task 1 got no theta at all: 'stop'
  ASSERT_EQ(s.starts.size(), 2u);
  EXPECT_EQ(s.starts[1].theta, kThetaInit);
  ASSERT_EQ(s.decisions.size(), 3u);
  EXPECT_EQ(s.decisions[0].accepted, 0);
  EXPECT_NE(s.decisions[0].reason.find("still waiting for an acceptable theta"), std::string::npos)
      << s.decisions[0].reason;
  EXPECT_EQ(s.decisions[1].task, -1);
  EXPECT_EQ(s.decisions[1].reason,
            "no acceptable theta from task 0 within 0.25 s; the next task runs with the same "
            "theta");
  EXPECT_EQ(s.decisions[2].reason,
            "no theta from task 1 within 0.25 s on FFRIG_THETA; no-theta policy 'stop': the "
            "session ends");
  EXPECT_EQ(s.heartbeat().state().code, ffrig_lcm::heartbeat_t::SESSION_STOPPED);
}

TEST(ControllerNode, NoThetaRepeatRunsTheNextTaskWithTheSameTheta) {
  ControllerSession s(session_config("no_theta = \"repeat\"\n"));
  EXPECT_EQ(s.run(), 0);
  ASSERT_EQ(s.starts.size(), 2u);
  EXPECT_EQ(s.starts[1].theta, kThetaInit);
  ASSERT_EQ(s.decisions.size(), 2u);
  EXPECT_EQ(s.decisions[0].for_task, 0);
  EXPECT_EQ(s.decisions[0].reason,
            "no theta from task 0 within 0.25 s on FFRIG_THETA; no-theta policy 'repeat': the "
            "next task runs with the same theta");
  // No theta within theta_reask_after: the task end went out again (for the logger and tuner).
  EXPECT_GE(std::count_if(s.ends.begin(), s.ends.end(), [](auto& e) { return e.task == 0; }), 2);
  EXPECT_EQ(s.summary()["updates_applied"], 0);
}

TEST(ControllerNode, NoThetaStopEndsTheSessionAfterTheFirstTask) {
  ControllerSession s(session_config("no_theta = \"stop\"\n"));
  EXPECT_EQ(s.run(), 4);
  EXPECT_EQ(s.starts.size(), 1u);
  ASSERT_EQ(s.decisions.size(), 1u);
  EXPECT_EQ(s.decisions[0].reason,
            "no theta from task 0 within 0.25 s on FFRIG_THETA; no-theta policy 'stop': the "
            "session ends");
  EXPECT_FALSE(s.summary()["complete"].get<bool>());
}

TEST(ControllerNode, NoThetaWaitTakesALateTheta) {
  // The tuner answers only the third task end (re-sent every 0.1 s): after theta_timeout.
  ControllerSession s(session_config("no_theta = \"wait\"\n", 1));
  const std::vector<double> next{20.0, 2e-5};
  s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
    if (nth == 4) s.send_theta(update(end.task, kThetaInit, next, "prop"));
  };
  EXPECT_EQ(s.run(), 0);
  ASSERT_EQ(s.decisions.size(), 1u);
  EXPECT_EQ(s.decisions[0].accepted, 1);
  EXPECT_EQ(s.decisions[0].theta, next);
}

TEST(ControllerNode, TheSameLateThetaUnderRepeatIsTooLate) {
  ControllerSession s(session_config("no_theta = \"repeat\"\n", 1));
  s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
    if (nth == 4) s.send_theta(update(end.task, kThetaInit, {20.0, 2e-5}, "prop"));
  };
  EXPECT_EQ(s.run(), 0);
  ASSERT_GE(s.decisions.size(), 1u);
  EXPECT_EQ(s.decisions[0].accepted, 0);
  EXPECT_EQ(s.summary()["final_theta"], kThetaInit);
}

TEST(ControllerNode, ARefusalIsAnswerEnoughForEveryPolicy) {
  for (const char* policy : {"wait", "repeat", "stop"}) {
    ControllerSession s(session_config(std::string("no_theta = \"") + policy + "\"\n"));
    s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
      if (nth == 1) s.refuse(end.task, "servo samples missing (k = 7..9)");
    };
    const int code = s.run();
    ASSERT_GE(s.decisions.size(), 1u) << policy;
    const std::string& why = s.decisions[0].reason;
    EXPECT_EQ(why.rfind("the tuner refused task 0: servo samples missing (k = 7..9); ", 0), 0u)
        << why;
    if (std::string(policy) == "stop") {
      EXPECT_EQ(code, 4);
      EXPECT_EQ(s.starts.size(), 1u);
      EXPECT_NE(why.find("'stop': the session ends"), std::string::npos) << why;
    } else {
      EXPECT_EQ(code, 0) << policy;
      EXPECT_EQ(s.starts.size(), 2u) << policy;
      EXPECT_NE(why.find("the next task runs with the same theta"), std::string::npos) << why;
    }
  }
}

TEST(ControllerNode, AThetaArrivingMidTaskIsJudgedAfterItOneSlotOnly) {
  ControllerSession s(session_config("", 1));
  const std::vector<double> next{20.0, 2e-5};
  s.during_task = [&](const ffrig_lcm::plant_input_t& u) {
    if (u.k == 100 && u.resend == 0) {
      s.send_theta(update(0, kThetaInit, {25.0, 2e-5}, "prop"));  // kept in the slot
      s.send_theta(update(0, kThetaInit, {26.0, 2e-5}, "prop"));  // the slot is full: dropped
      s.refuse(0, "a refusal during the task");                   // its own slot, then dropped
    }
  };
  s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
    if (nth == 1) s.send_theta(update(end.task, kThetaInit, next, "prop"));
  };
  EXPECT_EQ(s.run(), 0);
  ASSERT_EQ(s.decisions.size(), 2u);
  EXPECT_EQ(s.decisions[0].accepted, 0);
  EXPECT_EQ(s.decisions[0].reason,
            "theta from task 0 arrived while task 0 ran; theta changes only between tasks and "
            "must come from the task just run");
  EXPECT_EQ(s.decisions[0].theta, kThetaInit);
  // The refusal during the task did not trigger the no-theta policy: the answer after it counts.
  EXPECT_EQ(s.decisions[1].accepted, 1);
  EXPECT_EQ(s.decisions[1].theta, next);
  ASSERT_EQ(s.ends.size(), 1u);
  EXPECT_EQ(s.ends[0].samples_closed, 3000);
}

// [controller] frozen: a valid theta for every task comes and none is applied; every task runs
// with theta_init, and the session end and the summary say it was a frozen evaluation.
TEST(ControllerNode, AFrozenControllerAppliesNoTheta) {
  ControllerSession s(session_config("frozen = true\n", 3));
  s.tuner_script = [&](const ffrig_lcm::task_end_t& end, int nth) {
    if (nth == 1) s.send_theta(update(end.task, kThetaInit, {20.0, 2e-5}, "prop"));
  };
  EXPECT_EQ(s.run(), 0);
  ASSERT_EQ(s.starts.size(), 3u);
  for (const auto& st : s.starts) EXPECT_EQ(st.theta, kThetaInit) << "task " << st.task;
  ASSERT_GE(s.decisions.size(), 1u);  // the thetas were received, and refused
  for (const auto& d : s.decisions) {
    EXPECT_EQ(d.accepted, 0);
    EXPECT_EQ(d.theta, kThetaInit);
  }
  ASSERT_EQ(s.ends.size(), 3u);  // each task end once: no re-ask for a theta
  for (const auto& e : s.ends) {
    EXPECT_EQ(e.samples_closed, 3000);  // (loop allocations: see AppliesTheUpdateOfTheTaskJustRun)
  }
  ASSERT_EQ(s.session_ends.size(), 1u);
  EXPECT_EQ(s.session_ends[0].frozen, 1);
  EXPECT_EQ(s.session_ends[0].complete, 1);
  EXPECT_EQ(s.session_ends[0].updates_applied, 0);
  EXPECT_EQ(s.session_ends[0].final_theta, kThetaInit);
  const auto j = s.summary();
  EXPECT_TRUE(j["frozen"].get<bool>());
  EXPECT_EQ(j["updates_applied"], 0);
  EXPECT_EQ(j["final_theta"], kThetaInit);
}

// With no tuner, no-theta policy "stop" and a theta timeout far longer than the session: a frozen
// controller never waits, so it runs every task and ends complete well before one timeout.
TEST(ControllerNode, AFrozenControllerDoesNotWaitForATheta) {
  // session_config's 0.25 s would hide a wait among the tasks' own time: 60 s would not.
  LoadedConfig config = session_config("frozen = true\nno_theta = \"stop\"\n", 2);
  config.process.controller.theta_timeout = 60.0;
  config.process.controller.theta_reask_after = 30.0;
  const auto t0 = std::chrono::steady_clock::now();
  ControllerSession slow(config);
  EXPECT_EQ(slow.run(), 0);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(wall_s, 30.0);
  EXPECT_EQ(slow.starts.size(), 2u);
  EXPECT_TRUE(slow.decisions.empty());  // nothing came, nothing was decided
  EXPECT_EQ(slow.ends.size(), 2u);      // no task end re-sent to ask for a theta
  ASSERT_EQ(slow.session_ends.size(), 1u);
  EXPECT_EQ(slow.session_ends[0].reason, "");
  EXPECT_EQ(slow.summary()["updates_refused"], 0);
}

}  // namespace
}  // namespace ffrig::rig
