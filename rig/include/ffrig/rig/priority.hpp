// The nice value of a process that must never run above the control loop.
#pragma once

namespace ffrig::rig {

/// Sets the process's nice value to `nice` (config range 0..19: the logger and the tuner never
/// run above the control loop, README "The realtime clock"). Without the privilege it says so on
/// stderr and goes on. 0 leaves the priority as it is.
void raise_priority(int nice, const char* process);

}  // namespace ffrig::rig
