// The session report from messages alone (build_session_report) and from real files
// (read_session_log on a signed session.lcmlog, one event of it altered).
#include "ffrig/lab/session_report.hpp"
#include "ffrig/rig/channels.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <ffrig_lcm/heartbeat_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <filesystem>

#include "ffrig/lab/session_log.hpp"
#include "ffrig/records/task_end_json.hpp"
#include "ffrig/rig/numbered_log.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::lab {
namespace {

using nlohmann::json;

ffrig_lcm::task_start_t start(std::int64_t task, std::vector<double> theta) {
  ffrig_lcm::task_start_t m{};
  m.task = task;
  m.method = "prop";
  m.clock_mode = "lockstep";
  m.seed = 5;
  m.n_theta = 2;
  m.theta_names = {"a", "s"};
  m.theta = std::move(theta);
  return m;
}

ffrig_lcm::task_end_t end(std::int64_t task, std::vector<double> theta, bool usable = true) {
  ffrig_lcm::task_end_t m{};
  m.task = task;
  m.n_theta = 2;
  m.theta = std::move(theta);
  m.usable = usable ? 1 : 0;
  m.status = usable ? 0 : 1;
  m.reason = usable ? "" : "plant silent";
  m.overruns = 3;
  return m;
}

ffrig_lcm::theta_update_t update(std::int64_t task, std::vector<double> next, double half) {
  ffrig_lcm::theta_update_t m{};
  m.task = task;
  m.second_task = -1;
  m.method = "prop";
  m.n_theta = 2;
  m.theta_next = m.theta_prev = m.delta = next;  // every array of n_theta (LCM encodes them)
  m.std = {half / 1.96, half / 1.96};
  m.covariance = {{m.std[0] * m.std[0], 0.0}, {0.0, m.std[1] * m.std[1]}};
  for (double v : next) m.ci95_low.push_back(v - half), m.ci95_high.push_back(v + half);
  m.condition_number = 12.5;
  m.bootstrap_steps = 2;
  return m;
}

ffrig_lcm::theta_decision_t decision(std::int64_t for_task, bool accepted,
                                     std::vector<double> theta, std::string reason = "") {
  ffrig_lcm::theta_decision_t m{};
  m.task = for_task;
  m.for_task = for_task;
  m.accepted = accepted ? 1 : 0;
  m.reason = std::move(reason);
  m.n_theta = 2;
  m.theta = std::move(theta);
  return m;
}

ffrig_lcm::session_end_t session_end(bool complete, std::int64_t applied, std::int64_t refused,
                                     std::vector<double> theta, std::string reason = "") {
  ffrig_lcm::session_end_t m{};
  m.complete = complete ? 1 : 0;
  m.reason = std::move(reason);
  m.tasks_planned = 2;
  m.tasks_run = 2;
  m.updates_applied = applied;
  m.updates_refused = refused;
  m.converged_after = -1;
  m.n_theta = 2;
  m.final_theta = std::move(theta);
  return m;
}

const ReportContext kContext{"/s", "/s/rig.toml", Eigen::Vector2d(22.0, 3e-5)};

// Two tasks, each update applied; the last interval [21.9, 22.1] x [2.9e-5, 3.1e-5] holds theta0.
SessionMessages tuned_session() {
  SessionMessages s;
  s.starts[0] = start(0, {16.0, 1e-5});
  s.ends[0] = end(0, {16.0, 1e-5});
  s.updates[0] = update(0, {22.05, 3.05e-5}, 0.1);
  s.decisions.push_back(decision(0, true, {22.05, 3.05e-5}));
  s.starts[1] = start(1, {22.05, 3.05e-5});
  s.ends[1] = end(1, {22.05, 3.05e-5});
  s.updates[1] = update(1, {22.0, 3.0e-5}, 0.1);
  s.decisions.push_back(decision(1, true, {22.0, 3.0e-5}));
  s.end = session_end(true, 2, 0, {22.0, 3.0e-5});
  return s;
}

TEST(SessionReport, ATunedSessionIsCompleteAndConverged) {
  std::map<std::int64_t, TaskFileStats> files;
  files[0] = {"/s/task_0000.lcmlog", std::nullopt, 1e-4, 5e-4, 100};
  files[1] = {"/s/task_0001.lcmlog", std::string("3 of 100 servo samples missing"), 0, 0, 0};
  const json r = build_session_report(tuned_session(), files, kContext);
  EXPECT_EQ(r["outcome"], "complete: 2 tasks, 2 updates applied, converged");
  EXPECT_TRUE(r["tuned"]);
  EXPECT_TRUE(r["complete"]);
  EXPECT_TRUE(r["converged"]);
  EXPECT_TRUE(r["theta0_in_last_ci95"]);
  EXPECT_EQ(r["method"], "prop");
  EXPECT_EQ(r["seed"], 5);
  EXPECT_EQ(r["theta_names"], json({"a", "s"}));
  EXPECT_EQ(r["final_theta"], json({22.0, 3e-5}));
  EXPECT_EQ(r["final_theta_hex"], "0x1.6p+4 " + fmt::format("{:a}", 3e-5));
  EXPECT_EQ(r["relative_error"], json({0.0, 0.0}));
  ASSERT_EQ(r["tasks"].size(), 2u);
  const json& t0 = r["tasks"][0];
  EXPECT_EQ(t0["theta"], json({16.0, 1e-5}));
  EXPECT_EQ(t0["rms_e"], 1e-4);
  EXPECT_EQ(t0["max_abs_e"], 5e-4);
  EXPECT_EQ(t0["overruns"], 3);
  // The task end as controller.json spells it (records/task_end_json.hpp), its every key.
  const json end0 = records::task_end_json(tuned_session().ends.at(0));
  for (const auto& [key, value] : end0.items()) EXPECT_EQ(t0.at(key), value) << key;
  EXPECT_FALSE(t0.contains("error_rms_controller"));
  EXPECT_EQ(t0["theta_after"], json({22.05, 3.05e-5}));
  EXPECT_EQ(t0["decisions"][0]["accepted"], true);
  EXPECT_EQ(t0["update"]["theta_next"], json({22.05, 3.05e-5}));
  EXPECT_EQ(t0["update"]["ci95"][0], json({22.05 - 0.1, 22.05 + 0.1}));
  EXPECT_EQ(t0["update"]["cond"], 12.5);
  const json& t1 = r["tasks"][1];
  EXPECT_TRUE(t1["rms_e"].is_null());
  EXPECT_EQ(t1["log_error"], "3 of 100 servo samples missing");
  EXPECT_TRUE(r["problems"].empty());
}

TEST(SessionReport, AnIntervalMissingTheta0IsNotConverged) {
  SessionMessages s = tuned_session();
  s.updates[1] = update(1, {22.5, 3.0e-5}, 0.1);  // [22.4, 22.6] misses 22
  const json r = build_session_report(s, {}, kContext);
  EXPECT_FALSE(r["theta0_in_last_ci95"]);
  EXPECT_FALSE(r["converged"]);
  EXPECT_TRUE(r["tuned"]);  // it tuned, only not to theta0
  EXPECT_EQ(r["outcome"], "complete: 2 tasks, 2 updates applied, not converged");
}

// Two parameters, std 0.05 and 1e-7 (uncorrelated): theta0 = (22, 3e-5) 2.1 std off in the first
// lies outside its 95 % interval (1.96 std) but inside the joint 95 % region (chi2 = 2.1^2 = 4.41
// <= 5.99, the chi-squared quantile with 2 degrees of freedom): converged. At 2.5 std (6.25)
// it is outside both. With a correlation of 0.9 between the two, 2.1 std off in both
// (2 * 4.41 / 1.9 = 4.64) is inside; 2.1 std off in opposite directions (2 * 4.41 / 0.1 = 88)
// is far outside, though each parameter alone is as far off as before.
ffrig_lcm::theta_update_t update_at(std::vector<double> next, double std_a, double std_s,
                                    double correlation) {
  ffrig_lcm::theta_update_t m = update(1, next, 1.96 * std_a);
  m.std = {std_a, std_s};
  m.covariance = {{std_a * std_a, correlation * std_a * std_s},
                  {correlation * std_a * std_s, std_s * std_s}};
  m.ci95_low = {next[0] - 1.96 * std_a, next[1] - 1.96 * std_s};
  m.ci95_high = {next[0] + 1.96 * std_a, next[1] + 1.96 * std_s};
  return m;
}

TEST(SessionReport, ConvergedIsTheJointRegionNotEveryInterval) {
  const double sa = 0.05, ss = 1e-7;
  const auto report = [&](double off_a, double off_s, double correlation) {
    SessionMessages s = tuned_session();
    s.updates[1] = update_at({22.0 + off_a * sa, 3e-5 + off_s * ss}, sa, ss, correlation);
    return build_session_report(s, {}, kContext);
  };
  const json outside_one = report(2.1, 0.0, 0.0);
  EXPECT_FALSE(outside_one["theta0_in_last_ci95"]);
  EXPECT_NEAR(outside_one["theta0_chi2"].get<double>(), 4.41, 1e-6);
  EXPECT_TRUE(outside_one["theta0_in_last_region95"]);
  EXPECT_TRUE(outside_one["converged"]);
  EXPECT_EQ(outside_one["outcome"], "complete: 2 tasks, 2 updates applied, converged");

  const json far = report(2.5, 0.0, 0.0);
  EXPECT_NEAR(far["theta0_chi2"].get<double>(), 6.25, 1e-6);
  EXPECT_FALSE(far["theta0_in_last_region95"]);
  EXPECT_FALSE(far["converged"]);

  const json along = report(2.1, 2.1, 0.9);
  EXPECT_NEAR(along["theta0_chi2"].get<double>(), 2 * 4.41 / 1.9, 1e-6);
  EXPECT_TRUE(along["converged"]);
  const json across = report(2.1, -2.1, 0.9);
  EXPECT_NEAR(across["theta0_chi2"].get<double>(), 2 * 4.41 / 0.1, 1e-4);
  EXPECT_FALSE(across["converged"]);
  // The update keeps its covariance, row by row.
  EXPECT_EQ(across["tasks"][1]["update"]["covariance"][0][1], 0.9 * sa * ss);
}

TEST(SessionReport, WithoutACovarianceTheIntervalsDecide) {
  SessionMessages s = tuned_session();
  s.updates[1] = update_at({22.0 + 2.1 * 0.05, 3e-5}, 0.05, 1e-7, 0.0);
  s.updates[1].covariance = {{1.0, 2.0}, {2.0, 1.0}};  // not positive definite: not a covariance
  const json r = build_session_report(s, {}, kContext);
  EXPECT_TRUE(r["theta0_chi2"].is_null());
  EXPECT_FALSE(r["theta0_in_last_region95"]);
  EXPECT_FALSE(r["converged"]);
}

// Issue 29: a theta the guard refused, then the no-theta policy when the wait ended: two
// decisions for one task. The outcome counts the 2 tasks' updates, not the 4 decisions, and
// names the guard's reason, not the policy's.
TEST(SessionReport, RefusalAndPolicyDecisionsOfOneTaskCountOnce) {
  SessionMessages s = tuned_session();
  auto policy = [](std::int64_t for_task) {
    ffrig_lcm::theta_decision_t d = decision(for_task, false, {16.0, 1e-5},
                                             "no theta within 10 s; no-theta policy 'repeat': the "
                                             "next task runs with the same theta");
    d.task = -1;
    return d;
  };
  const std::string guard = "theta_s would move by 9.5e-08 from 0 (limit 0); still waiting";
  s.decisions = {decision(0, false, {16.0, 1e-5}, guard), policy(0),
                 decision(1, false, {16.0, 1e-5}, guard), policy(1)};
  s.end = session_end(true, 0, 4, {16.0, 1e-5});
  const json r = build_session_report(s, {}, kContext);
  EXPECT_EQ(r["updates_refused"], 4);  // the controller's count: decisions
  EXPECT_EQ(r["outcome"],
            "0 of 2 updates applied: every task refused (theta_s would move by 9.5e-08 from 0 "
            "(limit 0))");
  // One task refused so, one applied: "1 refused", not 2.
  s.decisions = {decision(0, true, {22.0, 3e-5}), decision(1, false, {22.0, 3e-5}, guard),
                 policy(1)};
  s.end = session_end(true, 1, 2, {22.0, 3e-5});
  const std::string outcome = build_session_report(s, {}, kContext)["outcome"];
  EXPECT_NE(outcome.find("2 tasks, 1 updates applied, 1 refused (theta_s would move"),
            std::string::npos)
      << outcome;
}

TEST(SessionReport, EveryUpdateRefusedIsNotTuned) {
  SessionMessages s = tuned_session();
  s.decisions = {decision(0, false, {16.0, 1e-5}, "servo samples missing; k = 10..19"),
                 decision(1, false, {16.0, 1e-5}, "servo samples missing; k = 3")};
  s.end = session_end(true, 0, 2, {16.0, 1e-5});
  const json r = build_session_report(s, {}, kContext);
  EXPECT_FALSE(r["tuned"]);
  EXPECT_FALSE(r["converged"]);
  EXPECT_EQ(r["updates_refused"], 2);
  EXPECT_EQ(r["outcome"], "0 of 2 updates applied: every task refused (servo samples missing)");
}

// [controller] frozen: two tasks with the same theta, no update, no decision.
SessionMessages frozen_session() {
  SessionMessages s;
  for (std::int64_t j = 0; j < 2; ++j) {
    s.starts[j] = start(j, {20.0, 2.5e-5});
    s.ends[j] = end(j, {20.0, 2.5e-5});
  }
  s.end = session_end(true, 0, 0, {20.0, 2.5e-5});
  s.end->frozen = 1;
  return s;
}

TEST(SessionReport, AFrozenEvaluationReportsItsErrorNotATuningFailure) {
  std::map<std::int64_t, TaskFileStats> files;
  files[0] = {"/s/task_0000.lcmlog", std::nullopt, 3e-6, 9e-6, 100};
  files[1] = {"/s/task_0001.lcmlog", std::nullopt, 4e-6, 7e-6, 100};
  const json r = build_session_report(frozen_session(), files, kContext);
  EXPECT_FALSE(r["tuned"]);
  EXPECT_TRUE(r["frozen"]);
  EXPECT_TRUE(r["evaluated"]);
  EXPECT_TRUE(r["complete"]);
  // rms over both tasks' samples: sqrt((9 + 16) / 2) 1e-6; max |e| the larger task maximum.
  EXPECT_DOUBLE_EQ(r["evaluation_rms_e"].get<double>(), std::sqrt(12.5) * 1e-6);
  EXPECT_EQ(r["evaluation_max_abs_e"], 9e-6);
  EXPECT_EQ(r["outcome"].get<std::string>().rfind(
                "frozen evaluation, nothing tuned: 2 tasks with theta = [20, 2.5e-05], rms e = "
                "3.5355e-06 m, max |e| = 9.0000e-06 m",
                0),
            0u)
      << r["outcome"];
}

TEST(SessionReport, AFrozenEvaluationWithAnUnreadableTaskIsNotEvaluated) {
  std::map<std::int64_t, TaskFileStats> files;
  files[0] = {"/s/task_0000.lcmlog", std::nullopt, 3e-6, 9e-6, 100};
  files[1] = {"/s/task_0001.lcmlog", std::string("3 of 100 servo samples missing"), 0, 0, 0};
  const json r = build_session_report(frozen_session(), files, kContext);
  EXPECT_FALSE(r["tuned"]);
  EXPECT_FALSE(r["evaluated"]);
  EXPECT_TRUE(r["evaluation_rms_e"].is_null());
  EXPECT_NE(r["outcome"].get<std::string>().find("incomplete"), std::string::npos) << r["outcome"];
}

TEST(SessionReport, ASessionWithoutItsEndIsNotComplete) {
  SessionMessages s = tuned_session();
  s.end.reset();
  s.starts[2] = start(2, {22.0, 3e-5});  // killed during task 2: a start, no end
  const json r = build_session_report(s, {}, kContext);
  EXPECT_FALSE(r["complete"]);
  EXPECT_FALSE(r["tuned"]);
  EXPECT_FALSE(r["converged"]);
  EXPECT_EQ(r["final_theta"], json({22.0, 3e-5}));  // the last decision's
  ASSERT_EQ(r["tasks"].size(), 3u);
  EXPECT_TRUE(r["tasks"][2]["status"].is_null());
  EXPECT_FALSE(r["tasks"][2]["usable"]);
  const std::string outcome = r["outcome"];
  EXPECT_EQ(outcome.rfind("stopped early: 3 tasks, 2 updates applied, not converged (no session "
                          "end in session.lcmlog",
                          0),
            0u)
      << outcome;
}

TEST(SessionReport, AStoppedSessionSaysWhy) {
  SessionMessages s = tuned_session();
  s.end = session_end(false, 2, 0, {22.0, 3e-5}, "the plant fell silent in task 1");
  const json r = build_session_report(s, {}, kContext);
  EXPECT_FALSE(r["tuned"]);
  EXPECT_EQ(r["stop_reason"], "the plant fell silent in task 1");
  EXPECT_EQ(r["outcome"],
            "stopped early: 2 tasks, 2 updates applied, not converged (the plant fell silent in "
            "task 1)");
}

TEST(SessionReport, LostDecisionsAreAProblemTheCountsComeFromTheController) {
  SessionMessages s = tuned_session();
  s.decisions.pop_back();  // one decision message was not logged
  const json r = build_session_report(s, {}, kContext);
  EXPECT_EQ(r["updates_applied"], 2);
  ASSERT_EQ(r["problems"].size(), 1u);
  EXPECT_NE(r["problems"][0].get<std::string>().find("1 and 0 decisions"), std::string::npos)
      << r["problems"][0];
  EXPECT_NE(r["outcome"].get<std::string>().find("; 1 problems in the logs"), std::string::npos);
}

// A real signed session.lcmlog: every message is read back; an altered event is left out and
// named; a heartbeat is kept (the MCAP export's).
TEST(SessionLog, ReadsASignedLogAndNamesAnAlteredEvent) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / "ffrig_session_log_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string key = (dir / "bus.key").string();
  rig::create_key_file(key);
  rig::AuthSettings auth;
  auth.key = rig::load_key_file(key);
  auth.session = 0x1234;
  rig::Signer signer(auth);
  const std::string path = (dir / "session.lcmlog").string();
  {
    rig::NumberedLog log(path, &signer);
    auto put = [&](const char* channel, const auto& m, bool alter = false) {
      std::vector<std::uint8_t> bytes = log.encoded(channel, m);
      if (alter) bytes[10] ^= 1;
      log.put_bytes(channel, std::move(bytes));
    };
    const SessionMessages s = tuned_session();
    put(rig::channel::kTaskStart, s.starts.at(0));
    ffrig_lcm::heartbeat_t h{};
    h.process = "ffrig-plant";
    put("FFRIG_HEARTBEAT_PLANT", h);
    put(rig::channel::kTaskEnd, s.ends.at(0));
    put(rig::channel::kTheta, s.updates.at(0));
    put(rig::channel::kThetaDecision, s.decisions[0]);
    put(rig::channel::kTaskStart, s.starts.at(1));
    put(rig::channel::kTaskEnd, s.ends.at(1), true);  // altered: refused
    put(rig::channel::kTheta, s.updates.at(1));
    put(rig::channel::kThetaDecision, s.decisions[1]);
    put(rig::channel::kSessionEnd, *s.end);
  }
  const SessionMessages got = read_session_log(path, {}, &auth);
  EXPECT_EQ(got.starts.size(), 2u);
  EXPECT_EQ(got.ends.size(), 1u);
  EXPECT_EQ(got.updates.size(), 2u);
  EXPECT_EQ(got.decisions.size(), 2u);
  ASSERT_EQ(got.heartbeats.size(), 1u);
  EXPECT_EQ(got.heartbeats[0].process, "ffrig-plant");
  ASSERT_TRUE(got.end.has_value());
  EXPECT_EQ(got.end->final_theta, (std::vector<double>{22.0, 3e-5}));
  ASSERT_EQ(got.problems.size(), 1u);
  EXPECT_NE(got.problems[0].find("event 6 at offset"), std::string::npos) << got.problems[0];
  EXPECT_NE(got.problems[0].find("on FFRIG_TASK_END: fails authentication"), std::string::npos)
      << got.problems[0];
  // The report still tells: task 1 has no end, and the problem is counted in the outcome.
  const json r = build_session_report(got, {}, kContext);
  EXPECT_TRUE(r["tasks"][1]["status"].is_null());
  EXPECT_NE(r["outcome"].get<std::string>().find("1 problems in the logs"), std::string::npos);
  // Without the key nothing verifies: a wrong key refuses every event.
  rig::AuthSettings other;
  other.key = rig::AuthKey{};
  EXPECT_EQ(read_session_log(path, {}, &other).problems.size(), 10u);
  fs::remove_all(dir);
}

// Issue 17: failed updates and warnings are in the outcome line, session.json and "ok".
ffrig_lcm::tuner_refusal_t refusal(std::int64_t task, std::string reason) {
  ffrig_lcm::tuner_refusal_t m{};
  m.task = task;
  m.source = "live";
  m.reason = std::move(reason);
  return m;
}

TEST(SessionReport, ABasisTheTunerRefusesEveryTaskIsAFailedSession) {
  SessionMessages s = tuned_session();
  s.updates.clear();
  s.decisions.clear();
  s.refusals[0] = refusal(0, "R_N is singular (condition 3e+17): the basis does not excite");
  s.refusals[1] = refusal(1, "R_N is singular (condition 3e+17): the basis does not excite");
  s.end = session_end(true, 0, 0, {16.0, 1e-5});  // the controller ran every task: complete
  const json r = build_session_report(s, {}, kContext);
  EXPECT_FALSE(r["tuned"]);
  EXPECT_FALSE(r["ok"]);
  EXPECT_EQ(r["updates_failed"], 2);
  EXPECT_EQ(r["failed_updates"][1]["task"], 1);
  EXPECT_EQ(r["outcome"],
            "0 of 2 updates applied: every update failed (task 0: the tuner refused it: R_N is "
            "singular (condition 3e+17): the basis does not excite)");
}

TEST(SessionReport, OneFailedUpdateIsNotCalledComplete) {
  SessionMessages s = tuned_session();
  s.updates.erase(1);
  s.decisions.pop_back();
  s.refusals[1] = refusal(1, "non-finite y at k = 7; from the plant");
  s.end = session_end(true, 1, 0, {22.05, 3.05e-5});
  const json r = build_session_report(s, {}, kContext);
  EXPECT_TRUE(r["tuned"]);  // one update applied: its theta is the session's result
  EXPECT_FALSE(r["ok"]);    // but the session exits non-zero
  EXPECT_EQ(r["updates_failed"], 1);
  EXPECT_EQ(r["outcome"],
            "updates failed: 2 tasks, 1 updates applied, converged; 1 updates failed (task 1: "
            "the tuner refused it: non-finite y at k = 7)");
}

TEST(SessionReport, AThetaKeptByTheStopRuleOrAForgedOneRefusedIsNoFailure) {
  SessionMessages s = tuned_session();
  // Task 0: a forged theta refused, then the tuner's accepted. Task 1: kept (stop = "keep").
  s.decisions = {
      decision(0, false, {16.0, 1e-5}, "theta for task 7, expected task 0"),
      decision(0, true, {22.05, 3.05e-5}),
      decision(1, false, {22.05, 3.05e-5}, "converged after task 1 (stop = \"keep\"): theta kept")};
  s.end = session_end(true, 1, 2, {22.05, 3.05e-5});
  const json r = build_session_report(s, {}, kContext);
  EXPECT_EQ(r["updates_failed"], 0);
  EXPECT_TRUE(r["ok"]);
  EXPECT_EQ(r["outcome"].get<std::string>().rfind("complete: 2 tasks, 1 updates applied", 0), 0u)
      << r["outcome"];
}

TEST(SessionReport, EveryUpdatesWarningIsCountedAndInTheOutcome) {
  SessionMessages s = tuned_session();
  s.updates[0].warnings = {"prop: the bootstrap did not settle within 30 steps"};
  s.updates[0].n_warnings = 1;
  s.updates[1].warnings = {"residual rms 4.1 lambda", "residual not white (Ljung-Box p = 1e-9)"};
  s.updates[1].n_warnings = 2;
  const json r = build_session_report(s, {}, kContext);
  EXPECT_TRUE(r["ok"]);  // warnings are told, they do not fail the session
  EXPECT_EQ(r["warnings_count"], 3);
  EXPECT_EQ(r["warnings"][0],
            json({{"task", 0},
                  {"method", "prop"},
                  {"warning", "prop: the bootstrap did not settle within 30 steps"}}));
  EXPECT_EQ(r["warnings"][2]["task"], 1);
  EXPECT_EQ(r["warnings"][2]["warning"], "residual not white (Ljung-Box p = 1e-9)");
  EXPECT_EQ(r["outcome"],
            "complete: 2 tasks, 2 updates applied, converged; 3 warnings (task 0: prop: the "
            "bootstrap did not settle within 30 steps)");
}

}  // namespace
}  // namespace ffrig::lab
