// A test-only fault at a chosen point: the integration tests kill a process at a task and a
// sample they choose, not after a sleep that may land anywhere on a fast or a loaded machine.
//
// FFRIG_TEST_SIGKILL_AT="TASK:K" in a process's environment: the process raises SIGKILL on itself
// when it reaches sample K of task TASK (the controller before it sends u(K), the plant before it
// answers u(K)). Unset, the check is one comparison per sample.
#pragma once

#include <cstdint>

namespace ffrig::rig {

class KillPoint {
 public:
  /// Reads FFRIG_TEST_SIGKILL_AT; `process` names the process in what it prints. A malformed
  /// value is named on stderr and ignored (no kill).
  explicit KillPoint(const char* process);

  /// Raises SIGKILL (after one line on stderr) if (task, k) is the kill point. Allocation-free.
  void at(std::int64_t task, std::int64_t k) const noexcept {
    if (k == k_ && task == task_) fire();
  }

 private:
  [[noreturn]] void fire() const noexcept;

  const char* process_;
  std::int64_t task_ = -1;
  std::int64_t k_ = -1;
};

}  // namespace ffrig::rig
