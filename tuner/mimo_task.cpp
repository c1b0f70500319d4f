#include "mimo_task.hpp"

#include <fmt/format.h>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {

MimoTaskData stack_axis_tasks(const MimoLoopModel& model, std::int64_t task,
                              const std::vector<const TaskData*>& axes,
                              const std::vector<std::string>& sources) {
  if (axes.size() != model.axes() || sources.size() != axes.size())
    throw LogFileError(
        fmt::format("task {}: {} axes' data for a {}-axis stage", task, axes.size(), model.axes()));
  MimoTaskData data;
  data.task = task;
  data.theta = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.cff.size()));
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const TaskData& t = *axes[a];
    const std::vector<Eigen::Index> rows = axis_parameters(model.cff, a);
    if (t.task != task)
      throw LogFileError(fmt::format("axis {}: {} holds task {}, not task {}", model.axis_names[a],
                                     sources[a], t.task, task));
    if (static_cast<std::size_t>(t.theta.size()) != rows.size())
      throw LogFileError(fmt::format("axis {}: task {} ran {} parameters, its row of Cff has {}",
                                     model.axis_names[a], task, t.theta.size(), rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i)
      data.theta[rows[i]] = t.theta[static_cast<Eigen::Index>(i)];
    data.r.push_back(t.r);
    data.u.push_back(t.u);
    data.y.push_back(t.y);
    data.e.push_back(t.e);
  }
  return data;
}

}  // namespace ffrig::rig
