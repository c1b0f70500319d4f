// Loss repair between the logger and the controller (README.md, "Faults"): after a task end the
// logger asks on FFRIG_REPAIR_REQUEST for the servo samples it missed, the controller sends its
// kept copies again. Requests come from the bus, so their length is checked before decoding.
#pragma once

#include <ffrig_lcm/repair_request_t.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ffrig::rig {

/// A request for `task` holding the first channel::kMaxRepairRanges of `missing` (ranges [first,
/// last]).
ffrig_lcm::repair_request_t make_repair_request(std::int64_t task,
                                                const std::vector<std::pair<long, long>>& missing,
                                                bool need_start);

/// Decodes a request without trusting its array length: "" on success, else what is wrong
/// (n_ranges outside 0..channel::kMaxRepairRanges, bytes that do not decode, first > last).
std::string decode_repair_request(const void* data, std::size_t size,
                                  ffrig_lcm::repair_request_t& out);

}  // namespace ffrig::rig
