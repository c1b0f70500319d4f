// A session's control traffic, as the logger recorded it in session.lcmlog: the task starts and
// ends, the tuner's updates and refusals, the controller's decisions, the task files, the
// processes' heartbeats and the session's end. What the session report (session_report.hpp) and
// the MCAP export (ffrig/import/session_mcap.hpp) are built from.
#pragma once

#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/session_end_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/message_bounds.hpp"

namespace ffrig::lab {

struct SessionMessages {
  // Per task id, the last copy (the controller re-publishes a task end until the logger has
  // the file; replays of a start repeat it).
  std::map<std::int64_t, ffrig_lcm::task_start_t> starts;
  std::map<std::int64_t, ffrig_lcm::task_end_t> ends;
  /// Keyed by the task the update follows: `task`, or `second_task` for an m2 pair.
  std::map<std::int64_t, ffrig_lcm::theta_update_t> updates;
  std::map<std::int64_t, ffrig_lcm::tuner_refusal_t> refusals;
  std::map<std::int64_t, ffrig_lcm::task_file_t> task_files;
  std::vector<ffrig_lcm::theta_decision_t> decisions;  ///< in the order they were logged
  std::vector<ffrig_lcm::heartbeat_t> heartbeats;      ///< every process's, in the logged order
  std::optional<ffrig_lcm::session_end_t> end;
  /// Events that were not used, each named (file, event, offset, channel, why).
  std::vector<std::string> problems;

  /// Adds one message (the LCM encoding, without the authentication trailer) logged on
  /// `channel`. Channels the report does not need (repair requests) are skipped;
  /// a message that fails its bounds or does not decode is a problem, named by `where`.
  void add(const std::string& channel, const std::uint8_t* data, std::size_t size,
           const rig::MessageBounds& bounds, const std::string& where);
};

/// Reads session.lcmlog strictly (task_log.hpp's reader). With a key in `auth` every event must
/// be authentic, of one session: an event that is not is left out and named in `problems`.
/// @throws rig::LogFileError if the file cannot be read or is not an LCM log.
/// The task file of task `id` in the session folder `dir`: the one the logger announced (by
/// name, in this folder: the folder may have moved since), else task_NNNN.lcmlog if it is
/// there, else "".
std::string task_file_of(const SessionMessages& log, std::int64_t id, const std::string& dir);

SessionMessages read_session_log(const std::string& path, const rig::MessageBounds& bounds,
                                 const rig::AuthSettings* auth);

}  // namespace ffrig::lab
