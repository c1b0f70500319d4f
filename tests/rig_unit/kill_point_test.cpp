// The test-only kill point (kill_point.hpp): FFRIG_TEST_SIGKILL_AT="TASK:K" kills the process at
// exactly that task and sample and nowhere else; unset or malformed, it never kills.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>

#include "ffrig/rig/kill_point.hpp"

namespace {

using ffrig::rig::KillPoint;

class KillPointTest : public ::testing::Test {
 protected:
  void TearDown() override { unsetenv("FFRIG_TEST_SIGKILL_AT"); }
};

TEST_F(KillPointTest, UnsetNeverKills) {
  unsetenv("FFRIG_TEST_SIGKILL_AT");
  const KillPoint p("test");
  for (std::int64_t task = 0; task < 3; ++task)
    for (std::int64_t k = 0; k < 100; ++k) p.at(task, k);
}

TEST_F(KillPointTest, KillsAtItsTaskAndSampleOnly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  setenv("FFRIG_TEST_SIGKILL_AT", "2:5", 1);
  const KillPoint p("test");
  p.at(2, 4);  // the sample before
  p.at(1, 5);  // the same sample of another task
  p.at(3, 5);
  EXPECT_EXIT(p.at(2, 5), ::testing::KilledBySignal(SIGKILL),
              "test: FFRIG_TEST_SIGKILL_AT: SIGKILL at task 2 sample 5");
}

TEST_F(KillPointTest, AMalformedValueIsNamedAndNeverKills) {
  for (const char* bad : {"2", "2:", "x:5", "2:5x", "-1:5", "2:-5", "2:5:7"}) {
    setenv("FFRIG_TEST_SIGKILL_AT", bad, 1);
    testing::internal::CaptureStderr();
    const KillPoint p("test");
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("is not TASK:K"), std::string::npos) << bad << ": " << err;
    for (std::int64_t task = 0; task < 3; ++task)
      for (std::int64_t k = 0; k < 10; ++k) p.at(task, k);
  }
}

}  // namespace
