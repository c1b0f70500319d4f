// The batched updates of a rational basis (rational_batched.hpp): each request's solve is core's
// (rational_solve), and the covariance's filter passes of all requests (h on the impulse and on
// every reversed instrument column, n_z + 1 signals per request) run side by side in the delta
// lanes of filter_lanes.hpp, whose lane i gives core's scalar bits for signal i alone. The
// update is then core's rational_update_from, so every bit is the reference's.
#include "ffrig/rational_batched.hpp"

#include <new>
#include <optional>
#include <utility>
#include <vector>

#include "ffrig/filter_lanes.hpp"
#include "ffrig/rational_estimator.hpp"

namespace ffrig {

namespace {

// Runs f for request i; an error other than bad_alloc becomes that request's error.
template <typename F>
bool guarded(UpdateAttempt& out, F&& f) {
  try {
    f();
    return true;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (...) {
    out.error = std::current_exception();
    return false;
  }
}

}  // namespace

void estimate_rational_updates(const LoopModel& model, const EstimatorConfig& config,
                               const UpdateRequest* requests, std::size_t count,
                               UpdateAttempt* out) {
  std::vector<std::optional<RationalSolve>> solves(count);
  std::vector<std::vector<std::vector<double>>> inputs(count), filtered(count);
  std::vector<const TransferFunction*> g;
  std::vector<const std::vector<double>*> x;
  std::vector<std::vector<double>*> y;
  std::vector<std::size_t> first(count + 1, 0);  // request i's signals: [first[i], first[i + 1])
  for (std::size_t i = 0; i < count; ++i) {
    out[i] = UpdateAttempt{};
    guarded(out[i], [&] {
      solves[i] = rational_solve(model, config, *requests[i].task, requests[i].second);
      inputs[i] = rational_sandwich_inputs(*solves[i]);
    });
    filtered[i].resize(inputs[i].size());
    for (std::size_t s = 0; s < inputs[i].size(); ++s) {
      g.push_back(&solves[i]->residual_filter);
      x.push_back(&inputs[i][s]);
      y.push_back(&filtered[i][s]);
    }
    first[i + 1] = g.size();
  }
  // One h that cannot be filtered (it would be that request's error in the reference) must not
  // fail the others: then each request's signals again on their own.
  UpdateAttempt batch;
  if (!guarded(batch, [&] { filter_signals_delta(g.data(), x.data(), y.data(), g.size()); })) {
    for (std::size_t i = 0; i < count; ++i)
      if (solves[i] && !guarded(out[i], [&] {
            filter_signals_delta(g.data() + first[i], x.data() + first[i], y.data() + first[i],
                                 first[i + 1] - first[i]);
          }))
        solves[i].reset();
  }
  for (std::size_t i = 0; i < count; ++i)
    if (solves[i])
      guarded(out[i], [&] {
        out[i].update = rational_update_from(model, config, *requests[i].task,
                                             std::move(*solves[i]), filtered[i]);
      });
}

}  // namespace ffrig
