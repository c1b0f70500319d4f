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

}  // namespace
}  // namespace ffrig::records
