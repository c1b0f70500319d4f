// session.json's record (records/session.hpp): what ffrig-report writes reads back as it was,
// byte for byte (a task with and without a task end, a task file read and one refused, an
// update, a parameter whose relative error is not a number), and a file that is not a report
// is named with the task and key that are wrong.
#include "ffrig/records/session.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace ffrig::records {
namespace {

SessionRecord two_task_session() {
  SessionRecord r;
  r.outcome = "stopped early: 2 tasks, 1 updates applied, not converged (shut down)";
  r.failed_updates = {{1, "the tuner refused it: too few samples"}};
  r.warnings = {{0, "prop", "bootstrap at its cap"}};
  r.updates_applied = 1;
  r.updates_refused = 0;
  r.stop_reason = "shut down";
  r.session = "/tmp/s";
  r.config = "/tmp/s/rig.toml";
  r.method = "prop";
  r.clock = "lockstep";
  r.seed = 7;
  r.theta_names = {"a", "s"};
  r.theta_units = std::vector<std::string>{"kg", "kg s^2"};
  r.theta0 = {22.0, 0.0};
  r.final_theta = {0.1 + 0.2, 1.0 / 3.0};
  r.final_theta_hex = "0x1.3333333333334p-2 0x1.5555555555555p-2";
  r.relative_error = {0.25, std::numeric_limits<double>::infinity()};  // theta0 = 0: null
  r.converged_after = -1;
  r.tasks_planned = 4;
  SessionTask t0;
  t0.task = 0;
  t0.theta = {16.0, 1e-5};
  t0.theta_hex = "0x1p+4 0x1.4f8b588e368f1p-17";
  t0.end.status = ffrig_lcm::task_end_t::STATUS_COMPLETE;
  t0.end.usable = true;
  t0.end.samples = t0.end.samples_closed = 6000;
  t0.end.error_rms = 1.5e-6;
  t0.end.latency_p50_us = -1.0;
  t0.log = TaskFileError{"/tmp/s/task_0000.lcmlog", std::nullopt, 1.25e-6, 4e-6};
  t0.decisions = {{0, true, ""}};
  t0.theta_after = std::vector<double>{21.0, 2e-5};
  SessionUpdate u;
  u.task = 0;
  u.method = "prop";
  u.theta_prev = {16.0, 1e-5};
  u.theta_next = {21.0, 2e-5};
  u.delta = {5.0, 1e-5};
  u.std = {0.1, 1e-7};
  u.ci95 = {{20.8, 21.2}, {1.9e-5, 2.1e-5}};
  u.cond = 12.5;
  u.residual_rms = 1e-6;
  u.samples = 6000;
  u.bootstrap_steps = 3;
  u.warnings = {"bootstrap at its cap"};
  t0.update = u;
  SessionTask t1;  // no task end logged, its file refused, the tuner refused the task
  t1.task = 1;
  t1.theta = {21.0, 2e-5};
  t1.theta_hex = "0x1.5p+4 0x1.4f8b588e368f1p-16";
  t1.end.reason = "no task end logged (the controller stopped during the task)";
  t1.log = TaskFileError{"/tmp/s/task_0001.lcmlog", std::string("checksum mismatch"), 0.0, 0.0};
  t1.refusal = "too few samples";
  r.tasks = {t0, t1};
  r.problems = {"session.lcmlog: cut off"};
  r.feedback = nlohmann::json{{"warnings", nlohmann::json::array()}};
  return r;
}

TEST(SessionRecord, ReadsBackByteForByte) {
  const std::string text = session_text(two_task_session());
  const SessionRecord back = parse_session(text, "session.json");
  EXPECT_EQ(session_text(back), text);
  EXPECT_EQ(back.tasks.at(1).end.status, ffrig_lcm::task_end_t::STATUS_NO_TASK_END);
  EXPECT_FALSE(back.tasks.at(1).end.measured());
  EXPECT_TRUE(std::isnan(back.relative_error.at(1)));  // written null
  EXPECT_EQ(back.tasks.at(0).update->ci95.at(1)[1], 2.1e-5);
}

TEST(SessionRecord, WritesTheSchemasSpelling) {
  const nlohmann::json j = to_json(two_task_session());
  EXPECT_EQ(j["updates_failed"], 1);
  EXPECT_EQ(j["warnings_count"], 1);
  EXPECT_TRUE(nlohmann::json::parse(j.dump())["relative_error"][1].is_null());  // no infinity
  EXPECT_TRUE(j["tasks"][1]["status"].is_null());  // session.json: null, controller.json: -1
  EXPECT_FALSE(j["tasks"][1].contains("samples"));
  EXPECT_TRUE(j["tasks"][1]["rms_e"].is_null());
  EXPECT_EQ(j["tasks"][1]["log_error"], "checksum mismatch");
  EXPECT_TRUE(j["tasks"][1]["theta_after"].is_null());
  EXPECT_EQ(j["tasks"][0]["error_rms"], 1.5e-6);  // the task end's (controller.json's) key
  EXPECT_FALSE(j.contains("evaluations"));
}

TEST(SessionRecord, AMultiAxisSessionHasItsAxes) {
  SessionRecord r = two_task_session();
  EXPECT_FALSE(to_json(r).contains("axes"));  // one axis: the file as before
  r.axes = std::vector<SessionAxis>{{"x",
                                     {"a[x,x]", "a[x,y]"},
                                     {22.0, 1.4},
                                     {2e-4, 2.5e-8},
                                     2.5e-8,
                                     std::vector<std::int64_t>{3, 0}},
                                    {"y", {"a[y,y]"}, {14.0}, {1e-4, 4e-8}, 4e-8, std::nullopt}};
  const std::string text = session_text(r);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["axes"][1]["name"], "y");
  EXPECT_EQ(j["axes"][0]["rms_e"][1], 2.5e-8);
  // A rig's late ticks per axis per task; ffrig-session's record has none.
  EXPECT_EQ(j["axes"][0]["overruns"], nlohmann::json::array({3, 0}));
  EXPECT_FALSE(j["axes"][1].contains("overruns"));
  const SessionRecord back = parse_session(text, "session.json");
  ASSERT_TRUE(back.axes);
  EXPECT_EQ(back.axes->at(0).theta_names.at(1), "a[x,y]");
  EXPECT_EQ(session_text(back), text);
  nlohmann::json bad = j;
  bad["axes"][1].erase("lambda");
  try {
    parse_session(bad.dump(), "s/session.json");
    ADD_FAILURE() << "accepted an axis without lambda";
  } catch (const RecordError& e) {
    EXPECT_NE(std::string(e.what()).find("s/session.json: axes[1]"), std::string::npos) << e.what();
  }
}

TEST(SessionRecord, AFileThatIsNotAReportIsNamed) {
  nlohmann::json j = to_json(two_task_session());
  j["tasks"][1].erase("theta_hex");
  try {
    parse_session(j.dump(), "s/session.json");
    ADD_FAILURE() << "a task without theta_hex was read";
  } catch (const RecordError& e) {
    EXPECT_STREQ(e.what(), "s/session.json: tasks[1] (task 1): no \"theta_hex\"");
  }
  j = to_json(two_task_session());
  j["tasks"][0]["status"] = 7;
  EXPECT_THROW(parse_session(j.dump(), "s"), RecordError);
  j = to_json(two_task_session());
  j["updates_failed"] = 2;  // not the count of failed_updates
  EXPECT_THROW(parse_session(j.dump(), "s"), RecordError);
  EXPECT_THROW(parse_session("{\"outcome\": ", "s"), RecordError);
}

}  // namespace
}  // namespace ffrig::records
