#include "ffrig/rational_batched.hpp"

#include <new>

#include "ffrig/rational_estimator.hpp"

namespace ffrig {

void estimate_rational_updates(const LoopModel& model, const EstimatorConfig& config,
                               const UpdateRequest* requests, std::size_t count,
                               UpdateAttempt* out) {
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = UpdateAttempt{};
    try {
      out[i].update =
          estimate_rational_update(model, config, *requests[i].task, requests[i].second);
    } catch (const std::bad_alloc&) {
      throw;
    } catch (...) {
      out[i].error = std::current_exception();
    }
  }
}

}  // namespace ffrig
