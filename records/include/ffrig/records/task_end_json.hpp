// A task end (FFRIG_TASK_END, lcmtypes/task_end_t.lcm) as JSON: one spelling for every file that
// holds one (controller.json's and session.json's tasks; schemas/controller.schema.json and
// session.schema.json), the message's own field names. Each file adds what only it knows (the
// controller its theta and p99.9 latency, the report the task file's servo error).
#pragma once

#include <cstdint>
#include <string>

#include <ffrig_lcm/task_end_t.hpp>
#include <nlohmann/json.hpp>

#include "ffrig/records/record_error.hpp"

namespace ffrig::records {

/// What a file keeps of a task end: the message without its task, theta and clock (the file's
/// task record has those). status STATUS_NO_TASK_END (controller.json only): the controller
/// stopped during the task; then there are no measures and only status, usable and reason are
/// written.
struct TaskEndRecord {
  std::int8_t status = ffrig_lcm::task_end_t::STATUS_NO_TASK_END;
  bool usable = false;
  std::string reason;
  std::int64_t samples = 0;  ///< [-] N planned
  std::int64_t samples_closed = 0;
  std::int64_t overruns = 0, resends = 0, stale_y = 0, loop_allocations = 0;
  double latency_p50_us = -1.0, latency_p99_us = -1.0, latency_max_us = -1.0;  ///< [us]
  double error_rms = 0.0;                                                      ///< [m]
  double duration_s = 0.0;                                                     ///< [s]

  bool measured() const { return status != ffrig_lcm::task_end_t::STATUS_NO_TASK_END; }
};

TaskEndRecord task_end_record(const ffrig_lcm::task_end_t& end);

/// status (task_end_t::STATUS_*), usable, reason and, when measured(): samples, samples_closed,
/// overruns, resends, stale_y, loop_allocations, latency_p50_us, latency_p99_us,
/// latency_max_us, error_rms, duration_s.
nlohmann::json to_json(const TaskEndRecord& end);
/// to_json(task_end_record(end)).
nlohmann::json task_end_json(const ffrig_lcm::task_end_t& end);
/// The reader of to_json: the measures are read when status is not STATUS_NO_TASK_END.
/// @throws RecordError naming `where`, the key and what is wrong with it.
TaskEndRecord task_end_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace ffrig::records
