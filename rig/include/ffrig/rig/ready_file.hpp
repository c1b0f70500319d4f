// Readiness as a file, not as words on stderr: a process started with --ready-file PATH writes
// PATH once it is ready (its bus open, its subscriptions made), so that a launcher waits for the
// file (and for the process not to have died) instead of reading the process's output.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace ffrig::rig {

/// Writes `path` atomically (PATH.tmp, then rename): a JSON object
/// {"process": PROCESS, "pid": PID, "utime": [us] CLOCK_REALTIME, "bus": BUS}. A reader sees
/// either no file or the whole one. "" does nothing. `extra`: more string members (ffrig-view:
/// its URL and token).
/// @throws IoError naming the path if it cannot be written.
void announce_ready(const std::string& path, const std::string& process,
                    const std::string& bus = "",
                    const std::vector<std::pair<std::string, std::string>>& extra = {});

}  // namespace ffrig::rig
