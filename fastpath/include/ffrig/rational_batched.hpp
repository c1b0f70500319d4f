// The batched estimator's lanes for a rational basis Cff = B/A (rational_estimator.hpp): each
// request is core's reference update of that request alone, so the bits are the reference's by
// construction. estimate_updates (batched_estimator.hpp) hands a rational model here; the
// polynomial lanes' kernels are not involved.
#pragma once

#include <cstddef>

#include "ffrig/batched_estimator.hpp"

namespace ffrig {

/// estimate_updates for model.basis.rational(): `out` must hold `count` entries. An error in one
/// request is that request's error only. Throws nothing but std::bad_alloc.
void estimate_rational_updates(const LoopModel& model, const EstimatorConfig& config,
                               const UpdateRequest* requests, std::size_t count,
                               UpdateAttempt* out);

}  // namespace ffrig
