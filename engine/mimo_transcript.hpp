// ffrig-session on a multi-axis config ([[axes]], two axes or more): the session's transcript
// (a line per axis per task, theta by name) and its session.json.
#pragma once

#include <string>

#include "ffrig/records/session.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {

/// Runs config.tasks tasks of MimoSession and prints the transcript; writes the session's
/// record to `session_json` unless it is "". Returns the exit code (0).
int run_mimo_transcript(const RigConfig& config, const std::string& config_path,
                        const std::string& session_json);

}  // namespace ffrig
