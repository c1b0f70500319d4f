#include "ffrig/rig/kill_point.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace ffrig::rig {

KillPoint::KillPoint(const char* process) : process_(process) {
  const char* v = std::getenv("FFRIG_TEST_SIGKILL_AT");
  if (v == nullptr || *v == '\0') return;
  long long task = -1, k = -1;
  char rest = 0;
  if (std::sscanf(v, "%lld:%lld%c", &task, &k, &rest) != 2 || task < 0 || k < 0) {
    fmt::print(stderr,
               "{}: FFRIG_TEST_SIGKILL_AT = \"{}\" is not TASK:K (two integers >= 0); "
               "no kill point\n",
               process, v);
    return;
  }
  task_ = task;
  k_ = k;
}

void KillPoint::fire() const noexcept {
  // write(2), not stdio: nothing is buffered or allocated on the way out.
  char line[160];
  const int n = std::snprintf(line, sizeof line,
                              "%s: FFRIG_TEST_SIGKILL_AT: SIGKILL at task %lld sample %lld\n",
                              process_, static_cast<long long>(task_), static_cast<long long>(k_));
  if (n > 0) {
    const ssize_t ignored = ::write(STDERR_FILENO, line, static_cast<std::size_t>(n));
    (void)ignored;
  }
  std::raise(SIGKILL);
  std::_Exit(137);  // not reached: SIGKILL cannot be caught
}

}  // namespace ffrig::rig
