// Where a process finds the bus key (auth.hpp), in one order shared by every program, so that a
// key made by `scripts/rig demo` is found by a program run on its session folder afterwards.
//
//   1. --key-file FILE                              named by the user: used, or an error
//   2. [lcm] key_file of the config (--config)      named by the user: used, or an error
//   3. [lcm] key_file of the rig.toml beside each file the program reads (a session folder's
//      config, as scripts/rig writes it)
//   4. $FFRIG_KEY_FILE                              the launcher's own override
//   5. $HOME/.config/ffrig/bus.key                  where scripts/rig creates the key
//
// Places 3-5 are looked in, not named: one without a key file goes on to the next. A key found
// there must belong to the user running the program (a copied folder's rig.toml cannot choose
// the key its own files are checked with). A key file that is there but unusable (mode,
// contents) is an error wherever it was found: another key is never taken silently instead.
#pragma once

#include <string>
#include <vector>

namespace ffrig::rig {

struct LcmSettings;
struct AuthOptions;

/// The key file chosen and the place it came from ("--key-file", "$HOME/.config/ffrig/bus.key",
/// "[lcm] key_file of /s/rig.toml beside /s/task_0003.lcmlog", ...).
struct FoundKeyFile {
  std::string path;
  std::string where;
};

/// The bus key file by the order above. `config` is the config file's path (for place 2's
/// words), `read_files` the files the program reads (place 3: the rig.toml in each one's
/// folder). @throws AuthError listing every place looked in and why each had no key.
FoundKeyFile find_key_file(const LcmSettings& lcm, const AuthOptions& cli,
                           const std::string& config, const std::vector<std::string>& read_files);

/// The [lcm] key_file of a config file, "" if it names none; bounded (a folder's rig.toml is
/// input like any other). A relative path is taken from the file's folder. @throws AuthError
/// naming the file if it is no TOML or too large.
std::string key_file_named_by(const std::string& toml_path);

}  // namespace ffrig::rig
