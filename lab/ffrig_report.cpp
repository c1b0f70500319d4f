// ffrig-report: the report of a rig session, from its folder alone. Reads session.lcmlog (the
// session's control traffic as the logger recorded it: task starts and ends, updates, refusals,
// decisions, task files, the session's end) and the task files (the servo error of each task),
// and writes session.json (session_report.hpp, with the config's feedback checks:
// feedback_report.hpp), servo.csv (task, k, t, r, y, e, u, u_ff, u_fb of every readable task:
// the figures' data) and loop.csv (L, S and T of the config's loop: loop.png's data). The config
// is the folder's rig.toml unless --config.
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
#include "ffrig/lab/session_log.hpp"
#include "ffrig/lab/session_report.hpp"
#include "ffrig/rig/auth_cli.hpp"
#include "ffrig/rig/guarded_main.hpp"
#include "ffrig/rig/messages.hpp"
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

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-report: a rig session's report from its folder alone: session.lcmlog and the task "
      "files -> session.json and servo.csv (the figures' data). Prints the outcome; exit 0 if the "
      "session tuned (a frozen evaluation: ran every task complete), 1 if not, 2 if no report "
      "could be made."};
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
  const rig::LoadedConfig config = rig::load_config(config_path, config_overrides);
  const rig::MessageBounds& bounds = config.process.lcm.bounds;
  const std::string log_path = (folder / "session.lcmlog").string();
  const rig::AuthSettings auth =
      rig::auth_settings(config.process.lcm, auth_options, config.path, {log_path});
  const SessionMessages log = read_session_log(log_path, bounds, &auth);

  if (out_path.empty()) out_path = (folder / "session.json").string();
  if (csv_path.empty()) csv_path = (folder / "servo.csv").string();
  if (loop_path.empty()) loop_path = (folder / "loop.csv").string();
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
      log, files, {folder.string(), config_path, config.rig.theta0, config.rig.basis.units()});
  add_feedback_checks(report, config_feedback_checks(config.rig));
  write_atomically(loop_path, loop_csv(config.rig));
  write_atomically(csv_path, csv);
  write_atomically(out_path, records::session_text(report));
  fmt::print("{}\n", report.outcome);
  return report.ok ? 0 : 1;  // tuned with no failed update, or evaluated
}

}  // namespace
}  // namespace ffrig::lab

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-report", ffrig::lab::run, argc, argv);
}
