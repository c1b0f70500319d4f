// SessionSummary (controller/session_summary.hpp): the keys of a task record as controller.json
// has them, the update counts, where a decision is recorded, and the round trip of an unfinished
// session through its file (the theta bit for bit, every task record as written).
#include "session_summary.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <ffrig_lcm/task_end_t.hpp>

#include <cstdio>
#include <fstream>
#include <set>
#include <string>

#include "ffrig/errors.hpp"

namespace ffrig::rig {
namespace {

TaskRecord run_task(std::int64_t task, std::vector<double> theta) {
  TaskRecord t;
  t.task = task;
  t.theta = std::move(theta);
  t.end.status = ffrig_lcm::task_end_t::STATUS_COMPLETE;
  t.end.usable = true;
  t.end.samples_closed = 3000;
  t.end.error_rms = 1.25e-6;
  t.end.latency_p50_us = -1.0;  // no answer measured: stays a float in the JSON
  return t;
}

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

std::string temp_path(const char* name) {
  return testing::TempDir() + name + std::to_string(::getpid()) + ".json";
}

TEST(SessionSummary, ARunTaskHasEveryMeasureADiedTaskOnlyItsStatus) {
  SessionSummary s;
  s.tasks.push_back(run_task(0, {16.0, 1e-5}));
  TaskRecord died;
  died.task = 1;
  died.theta = {16.0, 1e-5};
  died.end.status = ffrig_lcm::task_end_t::STATUS_NO_TASK_END;
  died.end.reason = "the controller stopped during the task";
  s.tasks.push_back(died);
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(
      keys(j["tasks"][0]),
      (std::set<std::string>{"task", "theta", "theta_hex", "status", "usable", "reason", "samples",
                             "samples_closed", "error_rms", "overruns", "resends", "stale_y",
                             "loop_allocations", "latency_p50_us", "latency_p99_us",
                             "latency_p999_us", "latency_max_us", "behind_max_us", "duration_s"}));
  EXPECT_EQ(keys(j["tasks"][1]),
            (std::set<std::string>{"task", "theta", "status", "usable", "reason"}));
  EXPECT_EQ(j["tasks"][1]["status"], -1);
  EXPECT_TRUE(j["tasks"][0]["latency_p50_us"].is_number_float());
  EXPECT_TRUE(j["tasks"][0]["samples_closed"].is_number_integer());
  EXPECT_EQ(j["tasks"][0]["theta_hex"], "0x1p+4 0x1.4f8b588e368f1p-17");
  EXPECT_EQ(keys(j), (std::set<std::string>{"complete", "finished", "tasks_run", "updates_applied",
                                            "updates_refused", "next_task", "repairs_sent",
                                            "method", "clock", "seed", "tasks", "final_theta",
                                            "final_theta_hex", "converged_after", "frozen"}));
  EXPECT_EQ(j["tasks_run"], 2);
}

TEST(SessionSummary, ADecisionGoesOnTheLastTaskOnlyAndIsCounted) {
  SessionSummary s;
  s.tasks.push_back(run_task(0, {16.0, 1e-5}));
  s.tasks.push_back(run_task(1, {16.0, 1e-5}));
  s.record_decision(0, {0, true, "", std::nullopt},
                    {20.0, 2e-5});  // task 0 is not the last: not recorded
  s.record_decision(1, {1, false, "too large", std::nullopt}, {16.0, 1e-5});
  s.record_decision(1, {-1, false, "no theta", std::nullopt}, {16.0, 1e-5});
  s.record_decision(1, {1, true, "", std::nullopt}, {21.0, 2e-5});
  EXPECT_TRUE(s.tasks[0].decisions.empty());
  ASSERT_EQ(s.tasks[1].decisions.size(), 3u);
  EXPECT_EQ(s.tasks[1].theta_after, (std::vector<double>{21.0, 2e-5}));
  EXPECT_EQ(s.updates().applied, 1);
  EXPECT_EQ(s.updates().refused, 2);
  const nlohmann::json j = to_json(s);
  EXPECT_EQ(j["updates_applied"], 1);
  EXPECT_EQ(j["updates_refused"], 2);
  EXPECT_FALSE(j["tasks"][0].contains("decisions"));
  EXPECT_FALSE(j["tasks"][0].contains("theta_after"));
  EXPECT_EQ(j["tasks"][1]["decisions"][1]["from_task"], -1);
  EXPECT_EQ(j["tasks"][1]["theta_after_hex"], "0x1.5p+4 0x1.4f8b588e368f1p-16");
}

TEST(SessionSummary, AnUnfinishedSessionReadsBackAsItWasWritten) {
  const std::string path = temp_path("ffrig-summary-resume-");
  SessionSummary s;
  s.finished = false;
  s.next_task = 3;
  s.repairs_sent = 17;
  s.tasks.push_back(run_task(0, {16.0, 1e-5}));
  s.tasks.back().repairs_sent = 17;
  s.tasks.back().task_file_complete = true;
  s.record_decision(0, {0, true, "", std::nullopt}, {0.1, -0.0});
  s.tasks.push_back(run_task(1, {0.1, -0.0}));
  s.final_theta = {0.1 + 0.2, 1.0 / 3.0};  // not exact in decimal: the hex keeps it
  write_summary(path, s);
  const auto u = read_unfinished_session(path, 2);
  std::remove(path.c_str());
  ASSERT_TRUE(u.has_value());
  EXPECT_EQ(u->next_task, 3);
  EXPECT_EQ(u->repairs_sent, 17);
  EXPECT_EQ(u->theta, s.final_theta);
  SessionSummary again = s;
  again.tasks = u->tasks;
  EXPECT_EQ(to_json(again), to_json(s));
}

TEST(SessionSummary, NoFileOrAFinishedSessionIsNotResumed) {
  const std::string path = temp_path("ffrig-summary-finished-");
  std::remove(path.c_str());
  EXPECT_FALSE(read_unfinished_session(path, 2).has_value());
  EXPECT_FALSE(read_unfinished_session("", 2).has_value());
  SessionSummary s;
  s.final_theta = {1.0, 2.0};
  write_summary(path, s);
  EXPECT_FALSE(read_unfinished_session(path, 2).has_value());
  std::remove(path.c_str());
}

TEST(SessionSummary, AResumeFileThatDoesNotFitIsNamed) {
  const std::string path = temp_path("ffrig-summary-bad-");
  SessionSummary s;
  s.finished = false;
  s.final_theta = {1.0, 2.0, 3.0};
  write_summary(path, s);
  try {
    read_unfinished_session(path, 2);
    ADD_FAILURE() << "a theta of 3 values resumed for a basis of 2";
  } catch (const ProtocolError& e) {
    EXPECT_STREQ(e.what(), "final_theta_hex holds 3 values, the basis 2");
  }
  std::ofstream(path) << "{\"finished\": false, \"next_task\": 1}";
  try {
    read_unfinished_session(path, 2);
    ADD_FAILURE() << "a summary without final_theta_hex resumed";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": cannot resume the session from it: "),
              std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ffrig::rig
