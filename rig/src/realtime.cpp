#include "ffrig/rig/realtime.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

namespace ffrig::rig {

void enter_realtime(const RealtimeRequest& request, const char* process) {
  std::vector<std::string> done, refused;
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(request.cpu), &set);
    if (sched_setaffinity(0, sizeof set, &set) == 0)
      done.push_back(fmt::format("pinned to CPU {}", request.cpu));
    else
      refused.push_back(fmt::format("CPU {} ({})", request.cpu, std::strerror(errno)));
  }
  if (request.lock_memory) {
    // MCL_FUTURE under a finite RLIMIT_MEMLOCK would make later allocations fail once the limit
    // is reached: lock only where the limit cannot bite (root / CAP_IPC_LOCK, or no limit).
    rlimit limit{};
    getrlimit(RLIMIT_MEMLOCK, &limit);
    if (geteuid() != 0 && limit.rlim_cur != RLIM_INFINITY)
      refused.push_back(
          fmt::format("mlockall (RLIMIT_MEMLOCK is {} KiB, not unlimited)", limit.rlim_cur / 1024));
    else if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
      done.push_back("memory locked");
    else
      refused.push_back(fmt::format("mlockall ({})", std::strerror(errno)));
  }
  if (request.priority > 0) {
    sched_param sp{};
    sp.sched_priority = request.priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0)
      done.push_back(fmt::format("SCHED_FIFO {}", request.priority));
    else
      refused.push_back(fmt::format("SCHED_FIFO {} ({})", request.priority, std::strerror(errno)));
  }
  if (!done.empty()) fmt::print("{}: real-time: {}\n", process, fmt::join(done, ", "));
  if (!refused.empty())
    fmt::print(stderr,
               "{}: warning: real-time set-up refused: {}; running without it (late ticks are "
               "waited for and counted, the data stay exact)\n",
               process, fmt::join(refused, ", "));
  std::fflush(stdout);
}

}  // namespace ffrig::rig
