#include "ffrig/rig/priority.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace ffrig::rig {

void raise_priority(int nice, const char* process) {
  if (nice == 0) return;
  if (setpriority(PRIO_PROCESS, 0, nice) != 0)
    fmt::print(stderr,
               "{}: cannot set nice {} ({}); under CPU load it may lose packets (counted and "
               "reported)\n",
               process, nice, std::strerror(errno));
}

}  // namespace ffrig::rig
