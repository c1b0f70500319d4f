// The servo error's figures of merit over a task: its RMS and its largest magnitude.
#pragma once

#include <vector>

namespace ffrig {

/// Root mean square and largest |.| of a signal.
struct ErrorStats {
  double rms = 0.0, max_abs = 0.0;
};
/// The plain form, sample after sample (the fast path's error_stats_fast is held to it).
ErrorStats error_stats(const std::vector<double>& e);

}  // namespace ffrig
