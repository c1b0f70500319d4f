// One task of the closed loop in-process: the controller and the plant objects stepped sample
// by sample, in the order the distributed rig runs them (u(k) first, then y(k)).
#pragma once

#include <cstdint>

#include "ffrig/controller.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig {

/// Runs task `task` of `realization` with Cff(theta) and fills `out` (buffers reused).
void run_task(FeedbackFeedforwardController& controller, PlantEmulator& plant,
              const Eigen::VectorXd& theta, std::int64_t task, std::uint64_t realization,
              TaskData& out);

}  // namespace ffrig
