// ffrig-key: the bus key's tools (README, "Security").
//   ffrig-key new FILE                 a new random key, mode 0600 (never overwrites)
//   ffrig-key reseal LOG OUT --config C
//        re-signs a logged task for the session of config C (its [lcm] key_file and session_id,
//        or --key-file / --session-id), after checking every event of LOG with the key. A
//        replay into a running rig is a replay attack unless the key's holder re-signs it:
//        `scripts/rig replay` runs this before lcm-logplayer.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {
namespace {

int reseal(const std::string& in, const std::string& out, const AuthSettings& auth) {
  const std::vector<LogEvent> events = read_log_file(in);
  LogVerifier verifier(*auth.key, 0);
  lcm::LogFile file(out, "w");
  if (!file.good()) throw LogFileError("cannot write " + out);
  Signer signer(auth);  // one new sender; the file's order is its sequence order
  std::vector<std::uint8_t> buf;
  for (const LogEvent& e : events) {
    std::string why;
    const long payload = verifier.check(e.channel, e.data, why);
    if (payload < 0)
      throw LogFileError(fmt::format("{}: event {} at offset {} on {} fails authentication: {}", in,
                                     e.eventnum, e.offset, e.channel, why));
    buf.assign(e.data.begin(), e.data.begin() + payload);
    buf.resize(static_cast<std::size_t>(payload) + kTrailerBytes);
    const std::size_t n =
        signer.seal(e.channel.c_str(), buf.data(), static_cast<std::size_t>(payload), buf.size());
    lcm::LogEvent ev;
    ev.eventnum = e.eventnum;
    ev.timestamp = e.timestamp;
    ev.channel = e.channel;
    ev.datalen = static_cast<int32_t>(n);
    ev.data = buf.data();
    if (file.writeEvent(&ev) != 0) throw LogFileError("cannot write " + out);
  }
  fmt::print(stderr, "ffrig-key: {} events of {} re-signed for session {} into {}\n", events.size(),
             in, session_id_text(auth.session), out);
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"ffrig-key: creates a bus key, or re-signs a logged task for another session."};
  app.require_subcommand(1);
  std::string key_path;
  CLI::App* create = app.add_subcommand("new", "a new random key file (mode 0600)");
  create->add_option("FILE", key_path, "where")->required();
  std::string config_path = default_config_path(), in, out;
  AuthOptions options;
  CLI::App* re = app.add_subcommand("reseal", "re-sign a task log for the config's session");
  re->add_option("LOG", in, "the logged task")->required();
  re->add_option("OUT", out, "the re-signed copy")->required();
  std::vector<std::string> config_overrides;
  add_override_option(*re, config_overrides);
  re->add_option("--config", config_path, "rig configuration (TOML), for [lcm]");
  add_auth_options(*re, options);
  CLI11_PARSE(app, argc, argv);
  if (create->parsed()) {
    create_key_file(key_path);
    fmt::print("ffrig-key: wrote a new key to {} (mode 0600)\n", key_path);
    return 0;
  }
  if (options.insecure) throw AuthError("reseal needs a key");
  const LoadedConfig config = load_config(config_path, config_overrides);
  return reseal(in, out, auth_settings(config.process.lcm, options, config.path, {in}));
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-key", ffrig::rig::run, argc, argv);
}
