// A task end as JSON once (records/task_end_json.hpp): the message's field names, the status as
// task_end_t's constant, and the session report's tasks spell it so (they used to say
// error_rms_controller where controller.json says error_rms).
#include "ffrig/records/task_end_json.hpp"

#include <gtest/gtest.h>

namespace ffrig::records {
namespace {

TEST(TaskEndJson, TheMessagesFieldsByTheirNames) {
  ffrig_lcm::task_end_t m{};
  m.status = ffrig_lcm::task_end_t::STATUS_SHUTDOWN;
  m.usable = 0;
  m.reason = "shut down";
  m.samples = 6000;
  m.samples_closed = 17;
  m.overruns = 1;
  m.resends = 2;
  m.stale_y = 3;
  m.loop_allocations = 4;
  m.latency_p50_us = 44.5;
  m.latency_p99_us = 113.75;
  m.latency_max_us = 595.5;
  m.error_rms = 1.5e-4;
  m.duration_s = 0.25;
  EXPECT_EQ(task_end_json(m), nlohmann::json::parse(R"({"status": 2, "usable": false,
      "reason": "shut down", "samples": 6000, "samples_closed": 17, "overruns": 1, "resends": 2,
      "stale_y": 3, "loop_allocations": 4, "latency_p50_us": 44.5, "latency_p99_us": 113.75,
      "latency_max_us": 595.5, "error_rms": 1.5e-4, "duration_s": 0.25})"));
}

TEST(TaskEndJson, ReadsBackAndATaskWithoutAnEndHasOnlyItsStatus) {
  ffrig_lcm::task_end_t m{};
  m.status = ffrig_lcm::task_end_t::STATUS_PLANT_SILENT;
  m.reason = "plant silent";
  m.samples = 6000;
  m.samples_closed = 17;
  m.latency_p50_us = -1.0;
  m.error_rms = 0.1 + 0.2;
  const TaskEndRecord r = task_end_from_json(task_end_json(m), "t");
  EXPECT_EQ(to_json(r), task_end_json(m));
  EXPECT_EQ(r.error_rms, 0.1 + 0.2);
  TaskEndRecord died;  // controller.json's task the controller stopped during
  died.reason = "the controller stopped during the task";
  EXPECT_EQ(to_json(died), nlohmann::json::parse(R"({"status": -1, "usable": false,
      "reason": "the controller stopped during the task"})"));
  EXPECT_FALSE(task_end_from_json(to_json(died), "t").measured());
  nlohmann::json no_samples = task_end_json(m);
  no_samples.erase("samples_closed");
  try {
    task_end_from_json(no_samples, "controller.json: task 3");
    ADD_FAILURE() << "a task end without samples_closed was read";
  } catch (const RecordError& e) {
    EXPECT_STREQ(e.what(), "controller.json: task 3: no \"samples_closed\"");
  }
}

}  // namespace
}  // namespace ffrig::records
