#include "mimo_offline.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>
#include <utility>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_estimator.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/session.hpp"
#include "mimo_task.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

// The session folder and file name of a task named by one axis's file SESSION/<axis>/NAME.
std::pair<fs::path, fs::path> task_of(const MimoRig& rig, const std::string& log) {
  const fs::path p(log);
  const std::string axis = p.parent_path().filename().string();
  for (std::size_t a = 0; a < rig.size(); ++a)
    if (rig.name(a) == axis) return {p.parent_path().parent_path(), p.filename()};
  throw ConfigError(fmt::format(
      "{}: not in an axis's folder: a multi-axis session's task files are SESSION/<axis>/"
      "task_NNNN.lcmlog (the axes: {}); --log names any one axis's file of a task, the other "
      "axes' files of it are read beside it",
      log, fmt::join(rig.model.axis_names, ", ")));
}

nlohmann::json axes_json(const MimoRig& rig, const Update& u,
                         const std::vector<std::string>& files) {
  const std::vector<std::string> names = rig.model.cff.names(rig.model.axis_names);
  nlohmann::json axes = nlohmann::json::array();
  for (std::size_t a = 0; a < rig.size(); ++a) {
    const std::vector<Eigen::Index> rows = axis_parameters(rig.model.cff, a);
    std::vector<std::string> row_names;
    for (Eigen::Index i : rows) row_names.push_back(names[static_cast<std::size_t>(i)]);
    const Eigen::VectorXd prev = select(u.theta_prev, rows), next = select(u.theta_next, rows);
    axes.push_back({{"name", rig.name(a)},
                    {"theta_names", row_names},
                    {"theta_prev", std::vector<double>(prev.data(), prev.data() + prev.size())},
                    {"theta_next", std::vector<double>(next.data(), next.data() + next.size())},
                    {"file", files[a]}});
  }
  return axes;
}

}  // namespace

int mimo_offline(const MimoRig& rig, const std::vector<std::string>& logs,
                 const AuthOptions& auth_options, std::ostream* json_out) {
  const AuthSettings auth = auth_settings(rig.process.lcm, auth_options, rig.path, logs);
  std::vector<std::pair<fs::path, fs::path>> tasks;  // each task once, in the order named
  for (const std::string& log : logs) {
    const auto t = task_of(rig, log);
    if (std::find(tasks.begin(), tasks.end(), t) == tasks.end()) tasks.push_back(t);
  }
  UpdateScheduler scheduler(rig.estimator.method);
  std::optional<MimoTaskData> first;
  std::optional<MimoUpdate> update;
  std::vector<std::string> files;
  try {
    for (const auto& [session, name] : tasks) {
      std::vector<TaskData> read;
      files.clear();
      for (std::size_t a = 0; a < rig.size(); ++a) {
        files.push_back((session / rig.name(a) / name).string());
        read.push_back(
            read_task_file(files.back(), rig.axes[a].rig, rig.process.lcm.bounds, &auth));
      }
      std::vector<const TaskData*> of;
      for (const TaskData& t : read) of.push_back(&t);
      MimoTaskData data = stack_axis_tasks(rig.model, read[0].task, of, files);
      const auto due = scheduler.task_finished(data.task, data.theta);
      if (!due) {
        first = std::move(data);
        continue;
      }
      update = due->second >= 0 ? estimate_mimo_update(rig.model, rig.estimator, *first, &data)
                                : estimate_mimo_update(rig.model, rig.estimator, data);
    }
  } catch (const Error& e) {
    fmt::print(stderr, "ffrig-tuner: {}\n", e.what());
    return 1;
  }
  if (!update) {
    fmt::print(stderr,
               "ffrig-tuner: method m2 needs two tasks run with the same theta (--log of each); "
               "{} given\n",
               tasks.size());
    return 1;
  }
  nlohmann::json j =
      update_json(update->update, rig.model.cff.names(rig.model.axis_names), files[0]);
  j["axes"] = axes_json(rig, update->update, files);
  const std::string line = j.dump();
  std::cout << line << std::endl;
  if (json_out) *json_out << line << std::endl;
  return 0;
}

}  // namespace ffrig::rig
