// ffrig-tuner --log on a multi-axis config (issue 26): the update of every theta from logged
// task files, printed as one JSON line, without a bus. A task of the session is every axis's
// file of it: each --log names any one axis's file SESSION/<axis>/task_NNNN.lcmlog (the folder
// its `ffrig-logger --axis` writes), and the files of the same name in every axis's folder
// beside it are that task (naming several axes' files of one task is the same task once). The
// files are read with each axis's one-axis view (bounds, authentication), stacked
// (stack_axis_tasks) and estimated with estimate_mimo_update, the code --watch and ffrig-session
// run, so the numbers are theirs bit for bit. m2: two tasks, in order.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/mimo_rig.hpp"

namespace ffrig::rig {

/// Prints the update as JSON (update_json of the stacked update, with "axes": per axis its
/// name, theta_names, theta_prev and theta_next of its row and its file) on stdout and
/// `json_out` (if not nullptr). 0, or 1 after naming on stderr what could not be used.
int mimo_offline(const MimoRig& rig, const std::vector<std::string>& logs,
                 const AuthOptions& auth_options, std::ostream* json_out);

}  // namespace ffrig::rig
