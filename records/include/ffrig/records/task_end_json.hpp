// A task end (FFRIG_TASK_END, lcmtypes/task_end_t.lcm) as JSON: one spelling for every file that
// holds one (controller.json's and session.json's tasks; schemas/task_end.schema.json), the
// message's own field names. Each file adds what only it knows (the controller its theta and
// p99.9 latency, the report the task file's servo error).
#pragma once

#include <ffrig_lcm/task_end_t.hpp>
#include <nlohmann/json.hpp>

namespace ffrig::records {

/// status (task_end_t::STATUS_*), usable, reason, samples, samples_closed, overruns, resends,
/// stale_y, loop_allocations, latency_p50_us, latency_p99_us, latency_max_us, error_rms,
/// duration_s.
nlohmann::json task_end_json(const ffrig_lcm::task_end_t& end);

}  // namespace ffrig::records
