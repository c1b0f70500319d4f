// The command-line options every rig process takes for authentication (auth.hpp).
#pragma once

#include <CLI/CLI.hpp>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {

inline void add_auth_options(CLI::App& app, AuthOptions& o) {
  app.add_option(
      "--key-file", o.key_file,
      "the bus key (64 hex digits, mode 0600; default: [lcm] key_file, else the rig.toml "
      "beside a file read, $FFRIG_KEY_FILE, ~/.config/ffrig/bus.key)");
  app.add_option("--session-id", o.session_id,
                 "the session's id, up to 16 hex digits (default: [lcm] session_id)");
  app.add_flag("--insecure", o.insecure,
               "run without a key: sign and check nothing (only on a bus every host of which is "
               "trusted)");
}

}  // namespace ffrig::rig
