#include "ffrig/records/task_end_json.hpp"

namespace ffrig::records {

nlohmann::json task_end_json(const ffrig_lcm::task_end_t& end) {
  return {{"status", end.status},
          {"usable", end.usable != 0},
          {"reason", end.reason},
          {"samples", end.samples},
          {"samples_closed", end.samples_closed},
          {"overruns", end.overruns},
          {"resends", end.resends},
          {"stale_y", end.stale_y},
          {"loop_allocations", end.loop_allocations},
          {"latency_p50_us", end.latency_p50_us},
          {"latency_p99_us", end.latency_p99_us},
          {"latency_max_us", end.latency_max_us},
          {"error_rms", end.error_rms},
          {"duration_s", end.duration_s}};
}

}  // namespace ffrig::records
