// ffrig-report: a session folder's logged tasks (index.json and the task_NNNN.lcmlog files the
// logger wrote) -> the servo error of every task. Prints JSON (per task: theta, samples, rms and
// max |e|, or why the file could not be read) and, with --csv, writes the samples
// (task, k, t, r, y, e) for the session plots. Reads the files as strictly as the tuner does.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "ffrig/config_file.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-report: the servo error of every logged task of a session folder (index.json and "
      "task_NNNN.lcmlog), as JSON; --csv writes the samples for plots."};
  std::string dir, config_path, csv_path;
  app.add_option("dir", dir, "session folder (the logger's --dir)")->required();
  app.add_option("--config", config_path,
                 "rig configuration the session ran with (default: the one index.json names)");
  app.add_option("--csv", csv_path, "write task,k,t,r,y,e of every readable task here");
  CLI11_PARSE(app, argc, argv);

  const fs::path index_path = fs::path(dir) / "index.json";
  std::ifstream index_file(index_path);
  if (!index_file) throw ConfigError("cannot read " + index_path.string());
  json index;
  try {
    index = json::parse(index_file);
  } catch (const json::exception& e) {
    throw ConfigError(index_path.string() + ": " + e.what());
  }
  if (config_path.empty()) config_path = index.value("config", default_config_path());
  const LoadedConfig config = load_config(config_path);
  const double Ts = config.rig.Ts;

  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) throw ConfigError("cannot write " + csv_path);
    csv << "task,k,t,r,y,e\n";
  }
  json tasks = json::array();
  int unreadable = 0;
  for (const json& entry : index.value("tasks", json::array())) {
    const std::string file = (fs::path(dir) / entry.value("file", "")).string();
    json t = {{"task", entry.value("task", -1)}, {"file", file}};
    try {
      const TaskData data = read_task_file(file, config.rig);
      double sum2 = 0.0, max_abs = 0.0;
      for (double e : data.e) {
        sum2 += e * e;
        max_abs = std::max(max_abs, std::abs(e));
      }
      t["theta"] = to_std(data.theta);
      t["samples"] = data.samples();
      t["rms_e"] = data.e.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(data.e.size()));
      t["max_abs_e"] = max_abs;
      if (csv)
        for (std::size_t k = 0; k < data.samples(); ++k)
          csv << fmt::format("{},{},{:.6f},{:.17g},{:.17g},{:.17g}\n", data.task, k,
                             static_cast<double>(k) * Ts, data.r[k], data.y[k], data.e[k]);
    } catch (const Error& e) {
      ++unreadable;
      t["error"] = e.what();
    }
    tasks.push_back(t);
  }
  fmt::print("{}\n", json({{"dir", dir}, {"config", config_path}, {"tasks", tasks}}).dump(1));
  return unreadable == 0 ? 0 : 1;
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-report", ffrig::rig::run, argc, argv);
}
