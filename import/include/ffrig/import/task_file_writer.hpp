// An imported task as a task file exactly like the logger's: a standard LCM log of the task
// start, N servo samples and the task end, every event sealed with the bus key (auth.hpp) as
// the logger's authenticated messages are, so that ffrig-tuner --log / --watch, lcm-logplayer
// (replay, --live) and ffrig-report take it as they take a logged task.
#pragma once

#include <string>

#include "ffrig/import/recording_check.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::import {

/// Writes `task` to `path` through `path`.part (fsynced, read back with the tuner's own reader
/// under `bounds` and `auth`, renamed): on any error nothing is left at `path` (an older file
/// there stays as it was). `source` names the recording in the task start.
/// @throws ImportError naming the file.
void write_task_file(const std::string& path, const ImportedTask& task, const RigConfig& config,
                     const rig::AuthSettings& auth, const std::string& source,
                     const rig::MessageBounds& bounds = {});

}  // namespace ffrig::import
