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

namespace ffrig::rig::test {

inline void write_sealed_task_file(const std::string& path, const testing::ExampleTask& t,
                                   const AuthSettings& auth) {
  lcm::LogFile log(path, "w");
  ASSERT_TRUE(log.good()) << path;
  Signer signer(auth);
  std::int64_t n = 0;
  auto put = [&](const char* channel, const auto& m) {
    std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()) + kTrailerBytes);
    const int size = m.encode(buf.data(), 0, static_cast<int>(buf.size()));
    const std::size_t sealed =
        signer.seal(channel, buf.data(), static_cast<std::size_t>(size), buf.size());
    lcm::LogEvent ev{};
    ev.eventnum = n;
    ev.timestamp = 1000 * n++;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(sealed);
    ev.data = buf.data();
    log.writeEvent(&ev);
  };
  put(channel::kTaskStart, t.start);
  for (const auto& s : t.servo) put(channel::kServo, s);
  put(channel::kTaskEnd, t.end);
}

}  // namespace ffrig::rig::test
