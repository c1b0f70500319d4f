// The stop rule's lines of ffrig-session's transcript, one- and multi-axis alike.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <optional>

#include "ffrig/stop_rule.hpp"

namespace ffrig {

/// "Wald test: ...", "converged after task j ...", "the session ends ..." as they apply, each
/// on its own line with the transcript's indent; `task` the update's.
inline void print_stop_lines(const std::optional<WaldTest>& wald, bool converged, bool session_ends,
                             std::int64_t task, const StopRule& stop) {
  if (wald)
    fmt::print("          Wald test: T = {:.3g} (critical {:.3g} at level {:g}, p = {:.3g}): {}\n",
               wald->statistic, wald->critical, stop.level, wald->p_value,
               wald->significant ? "significant update" : "insignificant update");
  if (converged)
    fmt::print("          converged after task {} (stop = \"{}\")\n", task,
               stop_policy_name(stop.policy));
  if (session_ends) fmt::print("          the session ends (stop = \"end\")\n");
}

}  // namespace ffrig
