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

/// One closed loop of run_tasks: the objects of one session and the task it runs.
struct LoopLane {
  FeedbackFeedforwardController* controller = nullptr;
  PlantEmulator* plant = nullptr;
  const Eigen::VectorXd* theta = nullptr;
  std::int64_t task = 0;
  std::uint64_t realization = 0;
  TaskData* out = nullptr;
};

/// run_task for several independent loops at once, sample by sample in lockstep: each lane gets
/// exactly the numbers run_task gives it (the same objects, the same calls in the same order
/// per lane), while the processor overlaps the lanes' recursions. The lanes must not share a
/// controller, a plant or an output.
void run_tasks(const LoopLane* lanes, std::size_t count);

}  // namespace ffrig
