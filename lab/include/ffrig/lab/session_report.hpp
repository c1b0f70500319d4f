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
};

/// session.json: outcome, tuned, updates_applied, updates_refused, complete, converged,
/// method, clock, seed, theta0, theta_names, theta_units, final_theta (and _hex), relative_error,
/// theta0_in_last_ci95, stop_reason, problems, and per task (by id): theta (and _hex), status,
/// usable, reason, rms_e, max_abs_e, log, log_error, overruns, resends, latency_p99_us,
/// duration_s, decisions, theta_after, update (theta_next, delta, std, ci95, cond, ...),
/// refusal; updates_failed and failed_updates (task, reason: the tuner refused the task or the
/// controller every theta for it), warnings (task, method, warning: every update's) and
/// warnings_count; ok (tuned and no update failed, or a frozen evaluation that ran).
nlohmann::json build_session_report(const SessionMessages& log,
                                    const std::map<std::int64_t, TaskFileStats>& files,
                                    const ReportContext& context);

/// "0x1.6p+4 0x1.f75104d551d69p-16": a theta's doubles exactly, as the controller's summary.
std::string hex_doubles(const std::vector<double>& v);

}  // namespace ffrig::lab
