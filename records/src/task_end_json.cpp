#include "ffrig/records/task_end_json.hpp"

#include "field.hpp"

namespace ffrig::records {

using detail::field;
using detail::number;

TaskEndRecord task_end_record(const ffrig_lcm::task_end_t& end) {
  TaskEndRecord r;
  r.status = end.status;
  r.usable = end.usable != 0;
  r.reason = end.reason;
  r.samples = end.samples;
  r.samples_closed = end.samples_closed;
  r.overruns = end.overruns;
  r.resends = end.resends;
  r.stale_y = end.stale_y;
  r.loop_allocations = end.loop_allocations;
  r.latency_p50_us = end.latency_p50_us;
  r.latency_p99_us = end.latency_p99_us;
  r.latency_max_us = end.latency_max_us;
  r.error_rms = end.error_rms;
  r.duration_s = end.duration_s;
  return r;
}

nlohmann::json to_json(const TaskEndRecord& end) {
  nlohmann::json j = {{"status", end.status}, {"usable", end.usable}, {"reason", end.reason}};
  if (!end.measured()) return j;
  j.update(nlohmann::json{{"samples", end.samples},
                          {"samples_closed", end.samples_closed},
                          {"overruns", end.overruns},
                          {"resends", end.resends},
                          {"stale_y", end.stale_y},
                          {"loop_allocations", end.loop_allocations},
                          {"latency_p50_us", end.latency_p50_us},
                          {"latency_p99_us", end.latency_p99_us},
                          {"latency_max_us", end.latency_max_us},
                          {"error_rms", end.error_rms},
                          {"duration_s", end.duration_s}});
  return j;
}

nlohmann::json task_end_json(const ffrig_lcm::task_end_t& end) {
  return to_json(task_end_record(end));
}

TaskEndRecord task_end_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw RecordError(where + ": not an object");
  TaskEndRecord r;
  const auto status = field<std::int64_t>(j, "status", where);
  using M = ffrig_lcm::task_end_t;
  if (status != M::STATUS_COMPLETE && status != M::STATUS_PLANT_SILENT &&
      status != M::STATUS_SHUTDOWN && status != M::STATUS_NO_TASK_END)
    throw RecordError(
        fmt::format("{}: \"status\" {} is none of task_end_t's STATUS_*", where, status));
  r.status = static_cast<std::int8_t>(status);
  r.usable = field<bool>(j, "usable", where);
  r.reason = field<std::string>(j, "reason", where);
  if (!r.measured()) return r;
  r.samples = field<std::int64_t>(j, "samples", where);
  r.samples_closed = field<std::int64_t>(j, "samples_closed", where);
  r.overruns = field<std::int64_t>(j, "overruns", where);
  r.resends = field<std::int64_t>(j, "resends", where);
  r.stale_y = field<std::int64_t>(j, "stale_y", where);
  r.loop_allocations = field<std::int64_t>(j, "loop_allocations", where);
  r.latency_p50_us = number(j, "latency_p50_us", where);
  r.latency_p99_us = number(j, "latency_p99_us", where);
  r.latency_max_us = number(j, "latency_max_us", where);
  r.error_rms = number(j, "error_rms", where);
  r.duration_s = number(j, "duration_s", where);
  return r;
}

}  // namespace ffrig::records
