// index.json: the logger's list of a session's task files (schemas/index.schema.json). Written
// by the logger alone (index_text), read back by a restarted logger (parse_index) and, through
// the schema, by the launcher (scripts/ffrig_rig/records.py). One entry per task file, in the
// order the files were closed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "ffrig/records/record_error.hpp"

namespace ffrig::records {

/// What the logger saw of a task whose start it received. A task cut off by a restart of the
/// logger (its task_NNNN.lcmlog.part adopted) has none of it.
struct LoggedTask {
  std::vector<double> theta;       ///< theta^j the task ran with (the task start's)
  std::int64_t samples = 0;        ///< [-] N planned
  std::int64_t servo_samples = 0;  ///< [-] servo samples in the file
  std::int64_t missing = 0;        ///< [-] servo samples never received
  std::vector<std::pair<std::int64_t, std::int64_t>> missing_ranges;  ///< [first, last] each
  std::int64_t duplicates = 0;        ///< [-] servo samples received twice with other content
  std::int64_t exact_duplicates = 0;  ///< [-] received twice byte for byte (dropped)
  std::int64_t repaired = 0;          ///< [-] servo samples after the task end (repairs, late)
  std::int64_t repair_requests = 0;   ///< [-] FFRIG_REPAIR_REQUEST sent for the task
  std::int64_t events = 0;            ///< [-] LCM events in the file
  bool tuner_accepts = false;         ///< complete and usable: the tuner's reader took it
};

struct IndexEntry {
  std::int64_t task = 0;
  std::string file;  ///< the task file's name in the session folder
  std::optional<LoggedTask> logged;
  bool complete = false;  ///< every sample, no conflicting duplicate, written whole
  bool failed = false;    ///< a write or fsync failed
  std::string problem;    ///< why it is not complete ("" if it is)
  std::string checksum_fnv1a64;
  /// The task end's status (ffrig_lcm::task_end_t::STATUS_*); none: no task end was logged
  /// (written "no task end").
  std::optional<std::int8_t> status;
  bool usable = false;  ///< the task end's, and the tuner's reader took the file
  std::string reason;   ///< the task end's reason (or why there is none)
};

struct SessionIndex {
  std::string dir;     ///< the session folder (absolute)
  std::string config;  ///< the config file the logger ran with
  std::vector<IndexEntry> tasks;
};

/// index.json's `status` of an entry without a task end.
inline constexpr const char* kNoTaskEnd = "no task end";

nlohmann::json to_json(const IndexEntry& entry);
nlohmann::json to_json(const SessionIndex& index);
/// The file's text: to_json, indented by 2, a newline at the end.
std::string index_text(const SessionIndex& index);

/// @throws RecordError naming `where` (the file), the entry and the key that is wrong.
IndexEntry parse_index_entry(const nlohmann::json& j, const std::string& where);
/// @throws RecordError if `text` is not JSON or not an index (`where`: the file, for the message).
SessionIndex parse_index(const std::string& text, const std::string& where);

}  // namespace ffrig::records
