// Several independent closed loops run sample by sample in lockstep, so that the processor
// overlaps their recursions: the fast path of core's run_task (closed_loop.hpp) for the
// engine's interleaved sessions.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

#include "ffrig/closed_loop.hpp"

namespace ffrig {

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
/// per lane). The lanes must not share a controller, a plant or an output.
void run_tasks(const LoopLane* lanes, std::size_t count);

}  // namespace ffrig
