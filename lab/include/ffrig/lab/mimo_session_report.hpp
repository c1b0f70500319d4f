// session.json of a multi-axis rig session (issue 26): each axis's folder (SESSION/NAME/, its
// logger's) is reported as a one-axis session (session_report.hpp) and the axes' records are
// stacked into the session's, with "axes": [{name, theta_names, final_theta, rms_e per task,
// lambda}] as ffrig-session --session-json writes it for the same config.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "ffrig/records/session.hpp"

namespace ffrig::lab {

/// What the stacking needs of the stage: the stacked theta's names and true values, and per
/// axis its name, its noise level and where its row's parameters stand in the stacked theta.
struct MimoReportContext {
  std::string session;  ///< the session folder
  std::string config;   ///< the config the session ran with
  std::vector<std::string> theta_names;
  Eigen::VectorXd theta0;  ///< stacked; empty: no true parameters (a custom stage)
  std::vector<std::string> axis_names;
  std::vector<double> lambda;                              ///< [m] per axis
  std::vector<std::vector<Eigen::Index>> axis_parameters;  ///< per axis (mimo_guard.hpp)
};

/// The session's record from the axes' records (in the axes' order). Its tasks are the task ids
/// every axis logged, theta stacked, one decision per axis; an update counts as applied if every
/// axis applied it (updates_applied is the fewest any axis applied); outcome, failed updates,
/// warnings and problems are the axes', each named by its axis. An axis's rms_e per task is its
/// task file's (the task end's where the file could not be read).
records::SessionRecord mimo_session_record(const std::vector<records::SessionRecord>& axes,
                                           const MimoReportContext& context);

}  // namespace ffrig::lab
