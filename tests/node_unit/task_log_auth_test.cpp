// The task-log reader on a task file as the logger writes it on an authenticated bus: every
// event sealed (its trailer after the LCM encoding). Read with the key, it gives the task's
// samples; an altered event or an unsealed file is refused naming the event; without a key
// (--insecure) the trailers are ignored and the same samples come out.
#include <gtest/gtest.h>
#include <unistd.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdlib>

#include "../rig_unit/example_task.hpp"
#include "ffrig/rig/task_log.hpp"
#include "memq_bus.hpp"
#include "sealed_task_file.hpp"

namespace ffrig::rig {
namespace {

// One file per process: ctest runs the tests of this binary in parallel processes.
std::string temp_path(const char* name) {
  return ::testing::TempDir() + std::to_string(::getpid()) + "-" + name;
}

using test::write_sealed_task_file;

class SealedTaskFile : public ::testing::Test {
 protected:
  void SetUp() override {
    config_ = paper_setup();
    config_.samples = 2000;
    task_ = testing::example_task(config_, 3);
    write_sealed_task_file(path_, task_, auth_);
  }
  void TearDown() override { ::unlink(path_.c_str()); }

  RigConfig config_;
  testing::ExampleTask task_;
  AuthSettings auth_ = test::test_auth();
  std::string path_ = temp_path("ffrig-node-sealed.lcmlog");
};

TEST_F(SealedTaskFile, ReadsBackWithTheKey) {
  const TaskData d = read_task_file(path_, config_, MessageBounds{}, &auth_);
  ASSERT_EQ(d.samples(), 2000u);
  // The example's made-up response: y(k) = r(k-1), e = r - y.
  for (std::size_t k : {0u, 1u, 57u, 1999u}) {
    EXPECT_EQ(d.r[k], task_.servo[k].r) << k;
    EXPECT_EQ(d.e[k], task_.servo[k].r - (k > 0 ? task_.servo[k - 1].r : 0.0)) << k;
  }
  EXPECT_EQ(d.theta, config_.theta_init);
}

TEST_F(SealedTaskFile, InsecureReadsTheSameSamples) {
  const TaskData with_key = read_task_file(path_, config_, MessageBounds{}, &auth_);
  const TaskData without = read_task_file(path_, config_, MessageBounds{}, nullptr);
  EXPECT_EQ(with_key.e, without.e);
  EXPECT_EQ(with_key.r, without.r);
}

TEST_F(SealedTaskFile, AnAlteredServoSampleIsRefusedNamingTheEvent) {
  auto events = read_log_file(path_);
  ASSERT_EQ(events.size(), 2002u);
  auto bytes = read_file_bytes(path_, 1 << 26);
  // Event 58 is servo sample k = 57; flip one bit of its y (the payload, before the trailer).
  const LogEvent& ev = events[58];
  const std::size_t header = 4 + 8 + 8 + 4 + 4 + ev.channel.size();
  constexpr std::size_t y_offset = 8 * 8;  // fingerprint, utime, task, k, r, u_ff, u_fb, u
  bytes[static_cast<std::size_t>(ev.offset) + header + y_offset + 3] ^= 0x10;
  try {
    task_from_log_bytes(bytes, "doctored", config_, MessageBounds{}, &auth_);
    FAIL() << "an altered event was accepted";
  } catch (const LogFileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("event 58"), std::string::npos) << what;
    EXPECT_NE(what.find("on FFRIG_SERVO fails authentication"), std::string::npos) << what;
  }
}

TEST_F(SealedTaskFile, AnotherKeyIsRefused) {
  AuthSettings other = auth_;
  (*other.key)[0] ^= 1;
  EXPECT_THROW(read_task_file(path_, config_, MessageBounds{}, &other), LogFileError);
}

TEST(UnsealedTaskFile, IsRefusedWithAKeyAndReadWithout) {
  RigConfig c = paper_setup();
  c.samples = 2000;
  const std::string path = temp_path("ffrig-node-unsealed.lcmlog");
  testing::write_task_file(path, testing::example_task(c, 0));
  const AuthSettings auth = test::test_auth();
  try {
    read_task_file(path, c, MessageBounds{}, &auth);
    ADD_FAILURE() << "an unsealed file was accepted with a key";
  } catch (const LogFileError& e) {
    EXPECT_NE(std::string(e.what()).find("event 0"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_task_file(path, c, MessageBounds{}, nullptr).samples(), 2000u);
  ::unlink(path.c_str());
}

}  // namespace
}  // namespace ffrig::rig
