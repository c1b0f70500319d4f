#include "ffrig/rig/key_lookup.hpp"

#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

// A config is a few kB; a rig.toml beside a task file is read only for one key, so anything
// far larger is not a session's config.
constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;

std::string home_key_file() {
  const char* home = std::getenv("HOME");
  std::string dir = home && *home ? home : "";
  if (dir.empty())
    if (const passwd* pw = getpwuid(geteuid())) dir = pw->pw_dir ? pw->pw_dir : "";
  return dir.empty() ? "" : dir + "/.config/ffrig/bus.key";
}

// Why a found (not named) key file cannot be taken, "" if it can: it must exist and belong to
// the user running the program. Its mode and contents are load_key_file's to judge.
std::string unusable(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0)
    return errno == ENOENT ? "no such file" : std::strerror(errno);
  if (st.st_uid != geteuid())
    return fmt::format(
        "owned by uid {}, not by uid {} who runs this: not trusted (a key found, not named, "
        "must be the user's own)",
        st.st_uid, geteuid());
  return "";
}

std::string same_file_or_path(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? path : p.string();
}

}  // namespace

std::string key_file_named_by(const std::string& toml_path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(toml_path, ec);
  if (ec) throw AuthError(fmt::format("{}: cannot read: {}", toml_path, ec.message()));
  if (size > kMaxConfigBytes)
    throw AuthError(fmt::format("{}: {} bytes, more than a config's {}: not read", toml_path, size,
                                kMaxConfigBytes));
  std::ifstream in(toml_path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  toml::table root;
  try {
    root = toml::parse(text.str(), toml_path);
  } catch (const toml::parse_error& e) {
    throw AuthError(fmt::format("{}: not TOML ({})", toml_path, e.description()));
  }
  const auto named = root["lcm"]["key_file"].value<std::string>();
  if (!named || named->empty()) return "";
  const fs::path key(*named);
  return key.is_absolute() ? key.string()
                           : (fs::path(toml_path).parent_path() / key).lexically_normal().string();
}

FoundKeyFile find_key_file(const LcmSettings& lcm, const AuthOptions& cli,
                           const std::string& config, const std::vector<std::string>& read_files) {
  // 1, 2: named by the user. load_key_file says what is wrong with it, naming the file.
  if (!cli.key_file.empty()) return {cli.key_file, "--key-file"};
  if (!lcm.key_file.empty()) return {lcm.key_file, "[lcm] key_file of " + config};

  std::vector<std::string> looked = {"--key-file: not given",
                                     fmt::format("[lcm] key_file of {}: empty", config)};
  // 3: the rig.toml beside each file read (each folder once; not the config itself again).
  std::set<std::string> folders;
  const std::string config_file = same_file_or_path(config);
  for (const std::string& f : read_files) {
    const fs::path folder = fs::absolute(f).lexically_normal().parent_path();
    if (!folders.insert(folder.string()).second) continue;
    const std::string toml = (folder / "rig.toml").string();
    const std::string where = fmt::format("[lcm] key_file of {} beside {}", toml, f);
    std::error_code ec;
    if (!fs::is_regular_file(toml, ec)) {
      looked.push_back(fmt::format("{}: no rig.toml there", where));
      continue;
    }
    if (same_file_or_path(toml) == config_file) continue;  // said above: it is the config
    std::string named;
    try {
      named = key_file_named_by(toml);
    } catch (const AuthError& e) {
      looked.push_back(fmt::format("{}: {}", where, e.what()));
      continue;
    }
    if (named.empty()) {
      looked.push_back(where + ": empty");
      continue;
    }
    if (const std::string why = unusable(named); !why.empty()) {
      looked.push_back(fmt::format("{}: names {}: {}", where, named, why));
      continue;
    }
    return {named, where};
  }

  // 4: the launcher's override, 5: where the launcher creates the key.
  if (const char* env = std::getenv("FFRIG_KEY_FILE"); env && *env) {
    const std::string why = unusable(env);
    if (why.empty()) return {env, "$FFRIG_KEY_FILE"};
    looked.push_back(fmt::format("$FFRIG_KEY_FILE = {}: {}", env, why));
  } else {
    looked.push_back("$FFRIG_KEY_FILE: not set");
  }
  const std::string home = home_key_file();
  if (home.empty()) {
    looked.push_back("~/.config/ffrig/bus.key: no home folder ($HOME unset)");
  } else {
    const std::string why = unusable(home);
    if (why.empty()) return {home, home};
    looked.push_back(fmt::format("{}: {}", home, why));
  }

  std::string text = "no key for the bus; looked in, in this order:";
  for (std::size_t i = 0; i < looked.size(); ++i)
    text += fmt::format("\n  {}. {}", i + 1, looked[i]);
  text += fmt::format(
      "\n  give --key-file FILE or [lcm] key_file in {} (scripts/rig up creates "
      "~/.config/ffrig/bus.key), or --insecure if every host on the bus is trusted",
      config);
  throw AuthError(text);
}

}  // namespace ffrig::rig
