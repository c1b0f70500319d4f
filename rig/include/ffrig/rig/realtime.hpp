// Real-time hygiene of the loop processes (ffrig-plant, ffrig-controller) in the realtime clock:
// SCHED_FIFO, locked memory, optional CPU pinning. Applied to the calling thread before the bus
// opens, so that every thread started afterwards (LCM's receive thread, the heartbeat) inherits
// the policy. On a kernel or user without the privilege the process runs on at normal priority
// after one warning line: the realtime clock keeps its data exact either way (README, "The
// realtime clock"); only the timing figures get worse.
#pragma once

namespace ffrig::rig {

struct RealtimeRequest {
  int priority = 0;          ///< SCHED_FIFO priority 1..99 (0: leave the policy as it is)
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;              ///< pin to this CPU (-1: no pinning)
};

/// Applies `request` to the calling thread. Prints one line on stdout saying what was applied,
/// and one warning line on stderr naming everything refused (EPERM, ...). Never throws.
void enter_realtime(const RealtimeRequest& request, const char* process);

}  // namespace ffrig::rig
