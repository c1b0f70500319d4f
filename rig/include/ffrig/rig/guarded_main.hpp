// The body of every process's main(): an escaping error becomes one line and exit code 2.
#pragma once

namespace ffrig::rig {

/// The body of every process's main(): runs `body` and turns an error escaping it (a bad config,
/// an unreachable bus, ...) into one line "PROCESS: what" on stderr and exit code 2.
int guarded_main(const char* process, int (*body)(int, char**), int argc, char** argv);

}  // namespace ffrig::rig
