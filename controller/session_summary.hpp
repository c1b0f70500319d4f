// The controller's session summary ([controller] summary, controller.json) as a struct: filled
// while the session runs, turned into JSON in one place (to_json) and read back in one place
// (read_unfinished_session) by a restarted controller. The keys and values are those of
// schemas/controller.schema.json.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ffrig/records/task_end_json.hpp"

namespace ffrig::rig {

/// One theta decision about a task (theta_decision_t as the summary keeps it).
struct SummaryDecision {
  std::int64_t from_task = -1;  // the task the theta came from; -1: no theta (a no-theta policy)
  bool accepted = false;
  std::string reason;
  std::optional<double> latency_ms;  // an applied theta's: last sample -> decided (the benches')
};

/// One task of the session.
struct TaskRecord {
  std::int64_t task = -1;
  std::vector<double> theta;  // the theta it ran with
  /// The task end as every file spells it (records/task_end_json.hpp); its status
  /// STATUS_NO_TASK_END (the default): the controller died in the task, no measures.
  records::TaskEndRecord end;
  // The loop's two figures the task end does not carry (written with a measured end).
  double latency_p999_us = -1.0, behind_max_us = 0.0;
  std::vector<SummaryDecision> decisions;
  std::vector<double> theta_after;           // theta after the last decision (if any)
  std::optional<std::int64_t> repairs_sent;  // servo samples sent again (logger announced it)
  std::optional<bool> task_file_complete;    // ... and whether the logger's file was complete
};

struct UpdateCounts {
  std::int64_t applied = 0, refused = 0;
};

struct SessionSummary {
  bool complete = false;  // every planned task ran
  bool finished = true;   // false: a progress file of a running (or killed) session
  std::int64_t next_task = 0;
  std::int64_t repairs_sent = 0;
  std::string method, clock;
  std::uint64_t seed = 0;
  std::vector<TaskRecord> tasks;
  std::vector<double> final_theta;
  std::int64_t converged_after = -1;
  bool frozen = false;

  /// The decisions of every task, counted (the outcome in numbers: a report cannot call a
  /// session that tuned nothing a success).
  UpdateCounts updates() const;
  /// A decision for task `for_task`: kept on its record if it is the last one (theta after it).
  void record_decision(std::int64_t for_task, const SummaryDecision& d,
                       const std::vector<double>& theta_now);
};

/// The summary's JSON (the keys of schemas/controller.schema.json).
nlohmann::json to_json(const SessionSummary& s);
/// Writes it to `path`, replaced whole (a temporary file renamed: a restarted controller reads
/// it to resume). A failure is said on stderr; the session goes on.
void write_summary(const std::string& path, const SessionSummary& s);

/// Where an unfinished session stopped (read from its summary file).
struct UnfinishedSession {
  std::int64_t next_task = 0;
  std::vector<double> theta;  // the theta after its last task (final_theta_hex)
  std::vector<TaskRecord> tasks;
  std::int64_t repairs_sent = 0;
};

/// The unfinished session at `path`, if there is one (no file, or a finished session: none).
/// @throws ProtocolError naming the file if it cannot be read or parsed or its theta does not
///         have `n_theta` values.
std::optional<UnfinishedSession> read_unfinished_session(const std::string& path,
                                                         std::size_t n_theta);

/// The hexadecimal floats of `v`, space-separated (exact; the summary's *_hex keys).
std::string hex_list(const std::vector<double>& v);

}  // namespace ffrig::rig
