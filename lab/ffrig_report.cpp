// ffrig-report: the report of a rig session, from its folder alone. Reads session.lcmlog (the
// session's control traffic as the logger recorded it: task starts and ends, updates, refusals,
// decisions, task files, the session's end) and the task files (the servo error of each task),
// and writes session.json (session_report.hpp, with the config's feedback checks:
// feedback_report.hpp), servo.csv (task, k, t, r, y, e, u, u_ff, u_fb of every readable task:
// the figures' data) and loop.csv (L, S and T of the config's loop: loop.png's data). The config
// is the folder's rig.toml unless --config. A multi-axis session: each axis's folder (SESSION/NAME,
// its logger's) is reported so, and session.json stacks the axes (mimo_session_report.hpp).
// Prints the outcome line; exit 0 if the session tuned (or, a frozen evaluation, ran every task
// complete), 1 if it did not (the report is written
// either way), 2 if no report could be made.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "ffrig/config_cli.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/lab/feedback_report.hpp"
#include "ffrig/lab/mimo_session_report.hpp"
#include "ffrig/lab/session_log.hpp"
#include "ffrig/lab/session_report.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/mimo_rig.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::lab {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) throw ConfigError("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw ConfigError("cannot write " + path);
}

// Where one folder's report goes (a multi-axis session: each axis's folder gets its own).
struct ReportFiles {
  std::string out, csv, loop;
};
/// FOLDER/session.json, servo.csv and loop.csv.
ReportFiles files_in(const fs::path& folder);

// The report of one folder's session.lcmlog and task files, run with `config` (a multi-axis
// session: an axis's one-axis view, `theta0` its row of the true parameters, `rows` where they
// stand in the stacked theta): session.json, servo.csv and loop.csv written to `files`; the
// record returned.
records::SessionRecord report_folder(const fs::path& folder, const std::string& config_path,
                                     const rig::LoadedConfig& config, const Eigen::VectorXd& theta0,
                                     const rig::AuthOptions& auth_options,
                                     const ReportFiles& files_out,
                                     const std::vector<Eigen::Index>& rows = {}) {
  const rig::MessageBounds& bounds = config.process.lcm.bounds;
  const std::string log_path = (folder / "session.lcmlog").string();
  const rig::AuthSettings auth =
      rig::auth_settings(config.process.lcm, auth_options, config.path, {log_path});
  const SessionMessages log = read_session_log(log_path, bounds, &auth);

  std::string csv = "task,k,t,r,y,e,u,u_ff,u_fb\n";
  std::map<std::int64_t, TaskFileStats> files;
  std::set<std::int64_t> ids;
  for (const auto& [id, m] : log.starts) ids.insert(id);
  for (const auto& [id, m] : log.ends) ids.insert(id);
  for (std::int64_t id : ids) {
    TaskFileStats st;
    st.file = task_file_of(log, id, folder.string());
    if (st.file.empty()) {
      st.error = "no task file was announced or is in the folder";
      files[id] = st;
      continue;
    }
    try {
      const rig::TaskWithInputSplit read =
          rig::read_task_file_with_input_split(st.file, config.rig, bounds, &auth);
      const TaskData& data = read.data;
      double sum2 = 0.0;
      for (double e : data.e) {
        sum2 += e * e;
        st.max_abs_e = std::max(st.max_abs_e, std::abs(e));
      }
      st.samples = static_cast<std::int64_t>(data.samples());
      st.rms_e = data.e.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(data.e.size()));
      for (std::size_t k = 0; k < data.samples(); ++k)
        csv += fmt::format("{},{},{:.6f},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
                           data.task, k, static_cast<double>(k) * config.rig.Ts, data.r[k],
                           data.y[k], data.e[k], data.u[k], read.u_ff[k], read.u_fb[k]);
    } catch (const Error& e) {
      st.error = e.what();
    }
    files[id] = st;
  }
  records::SessionRecord report = session_record(
      log, files, {folder.string(), config_path, theta0, config.rig.basis.units(), rows});
  add_feedback_checks(report, config_feedback_checks(config.rig));
  write_atomically(files_out.loop, loop_csv(config.rig));
  write_atomically(files_out.csv, csv);
  write_atomically(files_out.out, records::session_text(report));
  return report;
}

// A multi-axis session (issue 26): each axis's folder SESSION/NAME/ reported as its one-axis
// view (its own session.json, servo.csv, loop.csv there), then the axes stacked into
// SESSION/session.json with "axes" (mimo_session_report.hpp).
records::SessionRecord report_axes(const fs::path& folder, const std::string& config_path,
                                   const std::vector<std::string>& overrides,
                                   const rig::AuthOptions& auth_options,
                                   const std::string& out_path) {
  const rig::MimoRig stage = rig::load_mimo_rig(config_path, overrides);
  const rig::LoadedConfig base = rig::load_config(config_path, overrides);
  const MimoConfig& m = *base.rig.mimo;
  MimoReportContext c;
  c.session = folder.string();
  c.config = config_path;
  c.theta_names = stage.model.cff.names(stage.model.axis_names);
  if (!m.custom_plant) c.theta0 = mimo_theta0(m);
  c.axis_names = stage.model.axis_names;
  std::vector<records::SessionRecord> axes;
  for (std::size_t a = 0; a < stage.size(); ++a) {
    c.axis_parameters.push_back(axis_parameters(stage.model.cff, a));
    c.lambda.push_back(m.axes[a].lambda);
    const fs::path sub = folder / stage.name(a);
    if (!fs::is_directory(sub))
      throw ConfigError(fmt::format("{}: no folder of axis {} (its logger's, {})", folder.string(),
                                    stage.name(a), sub.string()));
    const Eigen::VectorXd row =
        c.theta0.size() ? select(c.theta0, c.axis_parameters.back()) : Eigen::VectorXd();
    axes.push_back(report_folder(sub, config_path, stage.axes[a], row, auth_options, files_in(sub),
                                 c.axis_parameters.back()));
  }
  records::SessionRecord report = mimo_session_record(axes, c);
  write_atomically(out_path.empty() ? (folder / "session.json").string() : out_path,
                   records::session_text(report));
  return report;
}

ReportFiles files_in(const fs::path& folder) {
  return {(folder / "session.json").string(), (folder / "servo.csv").string(),
          (folder / "loop.csv").string()};
}

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-report: a rig session's report from its folder alone: session.lcmlog and the task "
      "files -> session.json and servo.csv (the figures' data). Prints the outcome; exit 0 if the "
      "session tuned (a frozen evaluation: ran every task complete), 1 if not, 2 if no report "
      "could be made. A multi-axis session ([[axes]]): each axis's folder DIR/NAME/ gets its own "
      "report, DIR/session.json stacks them with \"axes\"."};
  std::string dir, config_path, out_path, csv_path;
  std::vector<std::string> config_overrides;
  app.add_option("dir", dir, "session folder (the logger's --dir)")->required();
  app.add_option("--config", config_path, "rig configuration (default: the folder's rig.toml)");
  add_override_option(app, config_overrides);
  app.add_option("--out", out_path, "write the report here (default DIR/session.json)");
  app.add_option("--csv", csv_path,
                 "write task,k,t,r,y,e,u,u_ff,u_fb here (default DIR/servo.csv)");
  std::string loop_path;
  app.add_option("--loop-csv", loop_path,
                 "write the loop's frequency response here (default DIR/loop.csv)");
  rig::AuthOptions auth_options;
  rig::add_auth_options(app, auth_options);
  CLI11_PARSE(app, argc, argv);

  const fs::path folder = fs::absolute(dir).lexically_normal();
  if (!fs::is_directory(folder)) throw ConfigError(dir + ": not a session folder");
  if (config_path.empty()) {
    config_path = (folder / "rig.toml").string();
    if (!fs::exists(config_path))
      throw ConfigError(dir + ": no rig.toml in the folder; give the session's config (--config)");
  }
  if (rig::is_multi_axis_config(config_path, config_overrides)) {
    const records::SessionRecord report =
        report_axes(folder, config_path, config_overrides, auth_options, out_path);
    fmt::print("{}\n", report.outcome);
    return report.ok ? 0 : 1;
  }
  const rig::LoadedConfig config = rig::load_config(config_path, config_overrides);
  ReportFiles files = files_in(folder);
  if (!out_path.empty()) files.out = out_path;
  if (!csv_path.empty()) files.csv = csv_path;
  if (!loop_path.empty()) files.loop = loop_path;
  const records::SessionRecord report =
      report_folder(folder, config_path, config, config.rig.theta0, auth_options, files);
  fmt::print("{}\n", report.outcome);
  return report.ok ? 0 : 1;  // tuned with no failed update, or evaluated
}

}  // namespace
}  // namespace ffrig::lab

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-report", ffrig::lab::run, argc, argv);
}
