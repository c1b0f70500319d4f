// A task file as the logger writes it on an authenticated bus: the example task's events, each
// sealed by `auth` (its trailer after the LCM encoding), in the standard LCM log format. For the
// task-log reader's and the tuner's tests.
#pragma once

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "../rig_unit/example_task.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/numbered_log.hpp"

namespace ffrig::rig::test {

inline void write_sealed_task_file(const std::string& path, const testing::ExampleTask& t,
                                   const AuthSettings& auth) {
  Signer signer(auth);
  NumberedLog log(path, &signer);
  log.put(channel::kTaskStart, t.start);
  for (const auto& s : t.servo) log.put(channel::kServo, s);
  log.put(channel::kTaskEnd, t.end);
}

}  // namespace ffrig::rig::test
