// The report of one rig session (session.json), built from what the session logged alone: its
// messages (session_log.hpp) and the servo error of each task file. It says what happened, not
// what was hoped: a session that applied no update, or did not end, is not "complete", and the
// one-line `outcome` says so.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/lab/session_log.hpp"
#include "ffrig/records/session.hpp"

namespace ffrig::lab {

/// The servo error of one logged task file (or why it could not be read).
struct TaskFileStats {
  std::string file;                  ///< the task file read
  std::optional<std::string> error;  ///< why it is unreadable or refused (then no numbers)
  double rms_e = 0.0;                ///< [m]
  double max_abs_e = 0.0;            ///< [m]
  std::int64_t samples = 0;
};

struct ReportContext {
  std::string session;     ///< the session folder
  std::string config;      ///< the config the session ran with
  Eigen::VectorXd theta0;  ///< [plant] theta0: the simulated plant's true parameters
  /// theta's unit per basis function (Basis::units), for the figures
  std::vector<std::string> theta_units = {};
  /// An axis of a multi-axis session: its parameters in the stacked theta. Its controller
  /// received the stacked update (it reports its row of it), and "converged" is the stop rule's
  /// verdict, as ffrig-session's record has it. Empty: a one-axis session.
  std::vector<Eigen::Index> rows = {};
};

/// session.json's record (records/session.hpp; schemas/session.schema.json, docs: "The rig's
/// JSON files"): the outcome line and its numbers, and per task (by id) its task end (the
/// controller.json spelling), the task file's servo error, the decisions and the update.
records::SessionRecord session_record(const SessionMessages& log,
                                      const std::map<std::int64_t, TaskFileStats>& files,
                                      const ReportContext& context);
/// records::to_json(session_record(...)): the file's JSON.
nlohmann::json build_session_report(const SessionMessages& log,
                                    const std::map<std::int64_t, TaskFileStats>& files,
                                    const ReportContext& context);

/// "0x1.6p+4 0x1.f75104d551d69p-16": a theta's doubles exactly, as the controller's summary.
std::string hex_doubles(const std::vector<double>& v);

}  // namespace ffrig::lab
