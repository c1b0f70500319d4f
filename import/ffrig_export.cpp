// ffrig-export: a tuned theta for a controller of one's own, as JSON, a C header or a .mat file.
//   ffrig-export SESSION_DIR [--format json|c|mat|mat73] [--out FILE]    the session's final theta
//   ffrig-export TUNER.json --config rig.toml [--format ...] [--out FILE] the last update's theta
// A session folder gives the theta the controller ended with (session.json's final_theta, after
// its last accepted update; a session that applied no update is refused: nothing was tuned). A
// tuner JSON (ffrig-tuner --json-out, one update per line) gives the last line's theta_next.
//   ffrig-export --mcap SESSION_DIR [-o FILE]   the whole session as MCAP (session_mcap.hpp), for
//                                               Foxglove and PlotJuggler (default DIR/session.mcap)
// Names, units and psi come from the config's basis (the folder's rig.toml unless --config); a
// source whose names differ from the basis is refused. Exit 0 written, 1 refused, 2 bad
// command line or config.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/import/mcap_writer.hpp"
#include "ffrig/import/recording.hpp"
#include "ffrig/import/session_mcap.hpp"
#include "ffrig/import/theta_export.hpp"
#include "ffrig/records/session.hpp"
#include "ffrig/regular_file.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::import {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::int64_t kMaxSourceBytes = 64u << 20;  // a session.json of 100 000 tasks fits

json read_json_file(const std::string& path, bool last_line) {
  std::istringstream in;
  try {
    in.str(read_regular_file(path, kMaxSourceBytes));  // regular_file.hpp: no FIFO, folder, device
  } catch (const FileError& e) {
    throw ImportError(e.what());
  }
  std::string text, line, last;
  long number = 0, last_number = 0;
  while (std::getline(in, line)) {
    ++number;
    text += line + "\n";
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line, last_number = number;
  }
  if (!in.eof()) throw ImportError(fmt::format("{}: cannot read", path));
  try {
    return json::parse(last_line ? last : text);
  } catch (const json::exception& e) {
    throw ImportError(last_line
                          ? fmt::format("{}:{}: not a JSON update: {}", path, last_number, e.what())
                          : fmt::format("{}: not JSON: {}", path, e.what()));
  }
}

std::vector<double> doubles_of(const json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array())
    throw ImportError(fmt::format("{}: no \"{}\" array", where, key));
  std::vector<double> v;
  for (const json& x : j[key]) {
    if (!x.is_number()) throw ImportError(fmt::format("{}: \"{}\" holds a non-number", where, key));
    v.push_back(x.get<double>());
  }
  return v;
}

// The session's final theta and which update it is from (session.json read by its one reader,
// records/session.hpp).
void from_session(const fs::path& dir, ThetaExport& t, bool allow_untuned) {
  const std::string path = (dir / "session.json").string();
  if (!fs::exists(path))
    throw ImportError(fmt::format("{}: no session.json; make it first (ffrig-report {})",
                                  dir.string(), dir.string()));
  records::SessionRecord s;
  try {
    s = records::parse_session(read_regular_file(path, kMaxSourceBytes), path);
  } catch (const FileError& e) {
    throw ImportError(e.what());
  } catch (const records::RecordError& e) {
    throw ImportError(e.what());
  }
  if (s.updates_applied <= 0 && !allow_untuned)
    throw ImportError(fmt::format(
        "{}: the session applied no update ({}); its theta is theta_init, nothing tuned to "
        "export (--allow-untuned exports it anyway)",
        path, s.outcome));
  // The last accepted decision: its update's task and instrument.
  std::string origin = s.updates_applied > 0 ? "final theta" : "final theta (no update applied)";
  for (const records::SessionTask& task : s.tasks)
    for (const records::SessionDecision& d : task.decisions)
      if (d.accepted)
        origin = fmt::format("final theta, from the update of task {} applied after task {}",
                             d.from_task, task.task);
  t.theta = Eigen::Map<const Eigen::VectorXd>(s.final_theta.data(),
                                              static_cast<Eigen::Index>(s.final_theta.size()));
  t.source = path;
  t.method = s.method.value_or("");
  t.origin = origin;
}

// The last update of a tuner JSON (one update per line).
void from_tuner_json(const std::string& path, ThetaExport& t) {
  const json u = read_json_file(path, true);
  const std::vector<double> theta = doubles_of(u, "theta_next", path);
  if (u.contains("names") && u["names"] != json(t.names))
    throw ImportError(fmt::format("{}: the update's names {} are not the config's basis {}", path,
                                  u["names"].dump(), json(t.names).dump()));
  t.theta =
      Eigen::Map<const Eigen::VectorXd>(theta.data(), static_cast<Eigen::Index>(theta.size()));
  t.source = path;
  t.method = u.value("method", std::string());
  t.origin =
      fmt::format("theta_next of the last update (task {})", u.value("task", std::int64_t{-1}));
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.flush();
  if (!out) throw ImportError(fmt::format("{}: cannot write", path));
}

// --mcap: the session folder `dir` as MCAP in `out` (default DIR/session.mcap).
int export_mcap(const std::string& dir, std::string config_path,
                const std::vector<std::string>& overrides, const rig::AuthOptions& auth_options,
                std::string out) {
  if (!fs::is_directory(dir)) throw ConfigError(dir + ": --mcap takes a session folder");
  if (config_path.empty()) config_path = (fs::path(dir) / "rig.toml").string();
  if (out.empty()) out = (fs::path(dir) / "session.mcap").string();
  const rig::LoadedConfig config = rig::load_config(config_path, overrides);
  const std::string log_path = (fs::path(dir) / "session.lcmlog").string();
  const rig::AuthSettings auth =
      rig::auth_settings(config.process.lcm, auth_options, config.path, {log_path});
  TopicCounts counts;
  try {
    counts = export_session_mcap(dir, config, auth, out);
  } catch (const ImportError& e) {
    fmt::print(stderr, "ffrig-export: {}\n", e.what());
    return 1;
  } catch (const McapError& e) {
    fmt::print(stderr, "ffrig-export: {}\n", e.what());
    return 1;
  }
  std::vector<std::string> shown;
  for (const auto& [topic, n] : counts) shown.push_back(fmt::format("{} {}", topic, n));
  fmt::print("ffrig-export: {} -> {} (mcap, zstd): {}\n", dir, out, fmt::join(shown, ", "));
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-export: a tuned theta for a controller of one's own, as JSON, a C header or a .mat "
      "file (names, units and psi from the config's basis). The source is a session folder (its "
      "final theta, after the last accepted update) or a tuner JSON (ffrig-tuner --json-out: the "
      "last update's theta_next)."};
  std::string source, config_path, out, format = "json", c_name = "ffrig_theta";
  std::vector<std::string> overrides;
  bool allow_untuned = false, mcap = false;
  rig::AuthOptions auth_options;
  app.add_option("source", source, "session folder, or a tuner JSON file")->required();
  CLI::Option* mcap_flag =
      app.add_flag("--mcap", mcap,
                   "write the whole session folder as MCAP (theta with its interval, decisions, "
                   "refusals, task ends, servo samples, heartbeats) for Foxglove and PlotJuggler");
  CLI::Option* format_option =
      app.add_option("--format", format, "json | c | mat (v5) | mat73")->capture_default_str();
  app.add_option("-o,--out", out,
                 "file to write (default: theta.json, theta.h or theta.mat beside the source; "
                 "--mcap: session.mcap in the folder)");
  app.add_option("--config", config_path,
                 "rig configuration (default: the session folder's rig.toml; for a tuner JSON "
                 "the shipped paper.toml)");
  add_override_option(app, overrides);
  CLI::Option* c_name_option =
      app.add_option("--c-name", c_name, "C: the array's name (its guard and macros in capitals)")
          ->capture_default_str();
  CLI::Option* untuned_flag = app.add_flag(
      "--allow-untuned", allow_untuned, "export a session's theta even if no update was applied");
  // --mcap writes the whole session, not a theta: the theta formats' options do not apply.
  mcap_flag->excludes(format_option)->excludes(c_name_option)->excludes(untuned_flag);
  rig::add_auth_options(app, auth_options);
  CLI11_PARSE(app, argc, argv);
  if (mcap) return export_mcap(source, config_path, overrides, auth_options, out);

  const std::string ext = format == "json"                       ? "json"
                          : format == "c"                        ? "h"
                          : format == "mat" || format == "mat73" ? "mat"
                                                                 : "";
  if (ext.empty()) throw ConfigError("--format " + format + ": give json, c, mat or mat73");
  const bool folder = fs::is_directory(source);
  if (config_path.empty())
    config_path = folder ? (fs::path(source) / "rig.toml").string() : default_config_path();
  const rig::LoadedConfig config = rig::load_config(config_path, overrides);
  ThetaExport t = theta_export_for(config.rig.basis, config.rig.Ts);
  try {
    if (folder)
      from_session(source, t, allow_untuned);
    else
      from_tuner_json(source, t);
    if (t.theta.size() != static_cast<Eigen::Index>(t.names.size()))
      throw ImportError(fmt::format("{}: theta has {} entries, the basis of {} has {}", t.source,
                                    t.theta.size(), config.path, t.names.size()));
    for (Eigen::Index i = 0; i < t.theta.size(); ++i)
      if (!std::isfinite(t.theta[i]))
        throw ImportError(fmt::format("{}: theta_{} = {} is not finite", t.source,
                                      t.names[static_cast<std::size_t>(i)], t.theta[i]));
    if (out.empty())
      out = ((folder ? fs::path(source) : fs::path(source).parent_path()) / ("theta." + ext))
                .string();
    if (format == "json")
      write_text(out, theta_json(t));
    else if (format == "c")
      write_text(out, theta_c_header(t, c_name));
    else
      write_theta_mat(out, t, format == "mat73" ? MatVersion::kV73 : MatVersion::kV5);
  } catch (const ImportError& e) {
    fmt::print(stderr, "ffrig-export: {}\n", e.what());
    return 1;
  }
  std::vector<std::string> shown;
  for (std::size_t i = 0; i < t.names.size(); ++i)
    shown.push_back(fmt::format("theta_{} = {:.9g}{}", t.names[i],
                                t.theta[static_cast<Eigen::Index>(i)],
                                t.units[i].empty() ? "" : " " + t.units[i]));
  fmt::print("ffrig-export: {} -> {} ({}): {}\n", t.source, out, format, fmt::join(shown, ", "));
  return 0;
}

}  // namespace
}  // namespace ffrig::import

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-export", ffrig::import::run, argc, argv);
}
