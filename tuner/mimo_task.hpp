// One task of a multi-axis stage from its axes' task data (issue 26): each axis's controller ran
// its row theta_a, its logger wrote its own task file; the axes' data of task j are task j of
// the session. ffrig-tuner --watch and --log (mimo_offline.hpp) stack them with this and run
// estimate_mimo_update on the result, the code ffrig-session runs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ffrig/mimo_estimator.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/session.hpp"

namespace ffrig::rig {

/// The stacked task `task` from every axis's data (in the axes' order): theta put together from
/// the rows (axis_parameters), r, u, y and e per axis. @throws LogFileError naming the axis (and
/// `sources[a]`, its file) when an axis's data do not fit its row or hold another task.
MimoTaskData stack_axis_tasks(const MimoLoopModel& model, std::int64_t task,
                              const std::vector<const TaskData*>& axes,
                              const std::vector<std::string>& sources);

}  // namespace ffrig::rig
