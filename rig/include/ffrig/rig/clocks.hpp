// The rig's two clocks: LCM's wall-clock utime and the monotonic clock the loops time with.
#pragma once

#include <cstdint>

namespace ffrig::rig {

/// [us] CLOCK_REALTIME (LCM's utime convention).
std::int64_t utime_now();
/// [ns] CLOCK_MONOTONIC.
std::int64_t monotonic_ns();
/// [ns] of a duration of `s` seconds, rounded to the nearest (the config's timeouts).
std::int64_t seconds_ns(double s);

}  // namespace ffrig::rig
