// session.json: the report of one rig session (schemas/session.schema.json). Written by
// ffrig-report alone (lab/src/session_report.cpp builds the record, to_json spells it), read by
// ffrig-export (parse_session) and, through the schema, by the launcher
// (scripts/ffrig_rig/records.py). The launcher's demo adds "evaluations" to the file; a C++
// reader keeps it as it is.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ffrig/records/record_error.hpp"
#include "ffrig/records/task_end_json.hpp"

namespace ffrig::records {

/// A controller's decision about a task's update (theta_decision_t).
struct SessionDecision {
  std::int64_t from_task = -1;  ///< the task the theta came from; -1: the no-theta policy's
  bool accepted = false;
  std::string reason;
};

/// The tuner's update from a task (theta_update_t).
struct SessionUpdate {
  std::int64_t task = 0;
  std::int64_t second_task = -1;  ///< m2: the task paired with it, else -1
  std::string method;
  std::vector<double> theta_prev, theta_next, delta, std;
  std::vector<std::array<double, 2>> ci95;  ///< [low, high] per parameter
  /// cov(theta^Delta), a row per parameter; empty in a session.json written before it was kept
  std::vector<std::vector<double>> covariance;
  double cond = 0.0;  ///< the normal equations' condition number
  double residual_rms = 0.0;
  std::int64_t samples = 0;
  std::int64_t bootstrap_steps = 0;
  std::vector<std::string> warnings;
};

/// The servo error of the task's file, as ffrig-report measured it.
struct TaskFileError {
  std::string file;                  ///< the task file read
  std::optional<std::string> error;  ///< why it is unreadable or refused (then no numbers)
  double rms_e = 0.0;                ///< [m]
  double max_abs_e = 0.0;            ///< [m]
};

struct SessionTask {
  std::int64_t task = 0;
  std::vector<double> theta;  ///< theta^j the task ran with
  std::string theta_hex;
  /// The task end (the controller.json spelling); status STATUS_NO_TASK_END: none was logged
  /// (written status null, usable false and this reason).
  TaskEndRecord end;
  std::optional<TaskFileError> log;  ///< none: no task file announced or in the folder
  std::vector<SessionDecision> decisions;
  std::optional<std::vector<double>> theta_after;  ///< after the task's last decision
  std::optional<SessionUpdate> update;
  std::optional<std::string> refusal;  ///< why the tuner refused the task
};

struct FailedUpdate {
  std::int64_t task = 0;
  std::string reason;
};

struct UpdateWarning {
  std::int64_t task = 0;
  std::string method, warning;
};

/// One axis of a multi-axis session (issue 26): its entries' theta, its error per task, its
/// noise level.
struct SessionAxis {
  std::string name;
  std::vector<std::string> theta_names;  ///< the entries that feed its drive, by name
  std::vector<double> final_theta;       ///< theirs, at the end
  std::vector<double> rms_e;             ///< [m] rms(e) of every task, in order
  double lambda = 0.0;                   ///< [m] the config's
  /// The rig's: its controller's late ticks in every task, in order (each axis counts its own;
  /// absent from ffrig-session's record, which has no clock).
  std::optional<std::vector<std::int64_t>> overruns;
};

struct SessionRecord {
  std::string outcome;  ///< one line: what happened
  bool tuned = false;
  bool ok = false;                           ///< ffrig-report's exit 0
  std::vector<FailedUpdate> failed_updates;  ///< (written with their count, updates_failed)
  std::vector<UpdateWarning> warnings;       ///< (and warnings_count)
  bool frozen = false;
  bool evaluated = false;
  std::optional<double> evaluation_rms_e, evaluation_max_abs_e;  ///< [m] when evaluated
  std::int64_t updates_applied = 0, updates_refused = 0;
  bool complete = false;
  std::string stop_reason;
  std::string session, config;
  std::optional<std::string> method, clock;  ///< none: no task start logged
  std::optional<std::int64_t> seed;
  std::vector<std::string> theta_names;
  std::optional<std::vector<std::string>> theta_units;
  std::vector<double> theta0;
  std::vector<double> final_theta;
  std::string final_theta_hex;
  std::vector<double> relative_error;  ///< NaN or infinite (theta0 = 0): written null
  bool theta0_in_last_ci95 = false;    ///< theta0 in every parameter's 95 % interval
  /// (theta0 - theta_next)' C^-1 (theta0 - theta_next) at the last update (C its covariance): a
  /// chi-squared with n_theta degrees of freedom where the intervals are right; none without one
  std::optional<double> theta0_chi2;
  /// theta0_chi2 within the chi-squared 95 % quantile: theta0 in the update's joint 95 % region
  bool theta0_in_last_region95 = false;
  bool converged = false;
  std::optional<std::int64_t> converged_after, tasks_planned;  ///< none: no session end
  std::vector<SessionTask> tasks;
  std::vector<std::string> problems;
  /// The config's feedback checks (lab/feedback_report.hpp's JSON, kept as it is).
  std::optional<nlohmann::json> feedback;
  /// The launcher's rows of `rig demo --evaluate-on` (kept as they are).
  std::optional<nlohmann::json> evaluations;
  /// A multi-axis session's axes (absent for one axis: the file is as before).
  std::optional<std::vector<SessionAxis>> axes;
};

nlohmann::json to_json(const SessionRecord& record);
/// The file's text: to_json, indented by 1, a newline at the end (ffrig-report's).
std::string session_text(const SessionRecord& record);

/// @throws RecordError if `text` is not JSON or not a session report (`where`: the file), naming
///         the task and key that is wrong.
SessionRecord parse_session(const std::string& text, const std::string& where);

}  // namespace ffrig::records
