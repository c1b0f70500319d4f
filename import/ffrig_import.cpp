// ffrig-import: a recording of one task made by another tool (a lab's own real-time target) ->
// a task file exactly like the logger's, so that `scripts/rig tune`, `compare`, `replay` and
// `ffrig-tuner --log / --live` work on it (README, "Tuning from recordings of a real stage";
// docs/importing.md).
//   ffrig-import REC.csv|REC.mat --out task.lcmlog --theta A,S [--config rig.toml] [options]
//   ffrig-import --export csv|mat|mat73 task.lcmlog --out REC.csv|REC.mat [--config rig.toml]
// Bad input is refused naming the file, the column or variable and the row; nothing is written
// then, and the exit code is 1 (2 for a bad command line or config).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <optional>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/import/csv_recording.hpp"
#include "ffrig/import/export.hpp"
#include "ffrig/import/mat_recording.hpp"
#include "ffrig/import/recording_check.hpp"
#include "ffrig/import/task_file_writer.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::import {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

struct Options {
  std::string file, out, theta, ts, format, reference = "recorded", export_format;
  std::string delimiter = ",";
  std::int64_t task = 0;
  SignalNames names;
  double ts_tolerance = 1e-3, e_tolerance = 1e-6, reference_tolerance = 1e-6;
  std::string r_scale = "1", y_scale = "1", e_scale = "1";
  bool no_scale_check = false;
};

int export_task(const Options& o, const rig::LoadedConfig& config, const rig::AuthSettings& auth) {
  const TaskData task = rig::read_task_file(o.file, config.rig, config.process.lcm.bounds, &auth);
  const std::string f = lower(o.export_format);
  if (f == "csv")
    export_csv(o.out, task, config.rig.Ts);
  else if (f == "mat" || f == "mat5")
    export_mat(o.out, task, config.rig.Ts, MatVersion::kV5);
  else if (f == "mat73")
    export_mat(o.out, task, config.rig.Ts, MatVersion::kV73);
  else
    throw ImportError(fmt::format("--export {}: give csv, mat (v5) or mat73", o.export_format));
  fmt::print(
      "ffrig-import: {} (task {}, {} samples, theta {}) -> {} ({}); import it back with "
      "--theta {}\n",
      o.file, task.task, task.samples(), rig::format_theta(task.theta), o.out, f,
      fmt::join(rig::to_std(task.theta), ","));
  return 0;
}

int import_recording(const Options& o, const rig::LoadedConfig& config,
                     const rig::AuthSettings& auth) {
  if (o.theta.empty())
    throw ImportError(
        fmt::format("give --theta: the theta the recording ran with, one value per {} ({})",
                    config.rig.basis.rational() ? "parameter, numerator first, then denominator"
                                                : "basis function",
                    fmt::join(config.rig.basis.names(), ", ")));
  ImportSettings s;
  s.theta = parse_number_list(o.theta, "--theta");
  if (!o.ts.empty()) s.Ts = parse_number(o.ts, "--ts");
  s.task = o.task;
  s.ts_tolerance = o.ts_tolerance;
  s.e_tolerance = o.e_tolerance;
  s.reference_tolerance = o.reference_tolerance;
  s.r_scale = parse_number(o.r_scale, "--r-scale");
  s.y_scale = parse_number(o.y_scale, "--y-scale");
  s.e_scale = parse_number(o.e_scale, "--e-scale");
  s.scale_check = !o.no_scale_check;
  if (o.reference == "config")
    s.reference = ReferenceRule::kConfig;
  else if (o.reference != "recorded")
    throw ImportError(fmt::format("--reference {}: give recorded or config", o.reference));
  if (o.delimiter.size() != 1)
    throw ImportError(fmt::format("--delimiter '{}': one character", o.delimiter));

  const std::string format = lower(o.format);
  const bool mat = format.empty() ? ends_with(lower(o.file), ".mat") || looks_like_mat_file(o.file)
                                  : format == "mat";
  if (!format.empty() && format != "mat" && format != "csv")
    throw ImportError(fmt::format("--format {}: give csv or mat", o.format));
  const std::int64_t max_rows = config.process.lcm.bounds.max_samples;
  const Recording rec = mat ? read_mat_recording(o.file, o.names, {max_rows})
                            : read_csv_recording(o.file, o.names, {o.delimiter[0], max_rows});
  const ImportedTask task = check_recording(rec, s, config.rig, config.path);
  for (const std::string& n : rec.notes) fmt::print(stderr, "ffrig-import: note: {}\n", n);
  for (const std::string& w : task.warnings) fmt::print(stderr, "ffrig-import: warning: {}\n", w);
  write_task_file(o.out, task, config.rig, auth, o.file, config.process.lcm.bounds);
  fmt::print(
      "ffrig-import: {} -> {}: task {}, {} samples, Ts {} s, theta {}, e {}, reference {}{}\n",
      o.file, o.out, task.data.task, task.data.samples(), task.Ts,
      rig::format_theta(task.data.theta), rec.e.present ? "recorded" : "r - y",
      task.config_reference ? "the config's" : "as recorded (not the config's)",
      auth.secure() ? "; signed with the bus key" : "; not signed (--insecure)");
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-import: a recording of one task (CSV with named columns, or MATLAB .mat v5 / v7.3) "
      "-> a task file like the logger's, for ffrig-tuner --log, scripts/rig tune / compare / "
      "replay. With --export: a logged task -> CSV or .mat."};
  Options o;
  std::string config_path = default_config_path();
  app.add_option("FILE", o.file, "the recording (or, with --export, the task file)")->required();
  app.add_option("--out", o.out, "the task file to write (with --export: the recording)")
      ->required();
  app.add_option("--config", config_path, "rig configuration (TOML): basis, Ts, Cfb, [lcm] key");
  app.add_option("--theta", o.theta,
                 "theta the recording ran with, comma-separated, one per basis function (a "
                 "rational basis: numerator first, then denominator)");
  app.add_option("--ts", o.ts, "[s] sample time, if the recording has no time column");
  app.add_option("--task", o.task, "task id of the task file (default 0)");
  app.add_option("--format", o.format, "csv or mat (default: from the file)");
  app.add_option("--t-name", o.names.t, "the time column / variable (default t)");
  app.add_option("--r-name", o.names.r, "the reference column / variable (default r)");
  app.add_option("--y-name", o.names.y, "the measured output column / variable (default y)");
  app.add_option("--e-name", o.names.e, "the servo error column / variable, if any (default e)");
  app.add_option("--u-name", o.names.u, "the plant input column / variable, if any (default u)");
  app.add_option("--delimiter", o.delimiter, "CSV field delimiter (default ,)");
  app.add_option("--reference", o.reference,
                 "recorded (default: r as recorded) or config (r must be the config's reference)");
  app.add_option("--reference-tolerance", o.reference_tolerance,
                 "|r - r_config| allowed, relative to max |r_config| (default 1e-6)");
  app.add_option("--ts-tolerance", o.ts_tolerance,
                 "time steps and Ts against the config's, relative (default 1e-3)");
  app.add_option("--e-tolerance", o.e_tolerance,
                 "|e - (r - y)| allowed, relative to max |r| (default 1e-6)");
  app.add_option("--r-scale", o.r_scale, "multiply r by this (units; e.g. 1e-3 for mm)");
  app.add_option("--y-scale", o.y_scale, "multiply y by this");
  app.add_option("--e-scale", o.e_scale, "multiply e by this (-1 for e = y - r)");
  app.add_flag("--no-scale-check", o.no_scale_check,
               "accept r and y of very different scales (refused by default: units)");
  app.add_option("--export", o.export_format,
                 "csv, mat or mat73: write the logged task FILE out as a recording instead");
  rig::AuthOptions auth_options;
  rig::add_auth_options(app, auth_options);
  CLI11_PARSE(app, argc, argv);

  const rig::LoadedConfig config = rig::load_config(config_path);
  // --export reads a task file: the rig.toml beside it may name the key (key_lookup.hpp).
  const rig::AuthSettings auth = rig::auth_settings(
      config.process.lcm, auth_options, config.path,
      o.export_format.empty() ? std::vector<std::string>{} : std::vector<std::string>{o.file});
  try {
    return o.export_format.empty() ? import_recording(o, config, auth)
                                   : export_task(o, config, auth);
  } catch (const Error& e) {
    fmt::print(stderr, "ffrig-import: {}; nothing written\n", e.what());
    return 1;
  }
}

}  // namespace
}  // namespace ffrig::import

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-import", ffrig::import::run, argc, argv);
}
