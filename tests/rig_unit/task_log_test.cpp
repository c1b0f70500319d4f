// The task-log reader on a task file built like the logger's: read back intact, and one flipped
// bit in a length field (issue 12: n_theta, 1.06 GB and 5.7 s) refused by name at once.
#include "ffrig/rig/task_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

#include "allocated_bytes.hpp"
#include "example_task.hpp"

namespace ffrig::rig {
namespace {

std::vector<std::uint8_t> example_file_bytes(
    const RigConfig& c, testing::ServoEvents servo = testing::ServoEvents::kSamples) {
  char path[] = "/tmp/ffrig-task-XXXXXX";
  const int fd = ::mkstemp(path);
  EXPECT_GE(fd, 0);
  ::close(fd);
  testing::write_task_file(path, testing::example_task(c, 0), servo);
  const auto bytes = read_file_bytes(path, 1 << 30);
  ::unlink(path);
  return bytes;
}

TEST(TaskLog, AnExampleTaskFileReadsBack) {
  const RigConfig c = paper_setup();
  const auto bytes = example_file_bytes(c);
  const TaskData t = task_from_log_bytes(bytes, "example", c, MessageBounds{});
  ASSERT_EQ(static_cast<long>(t.r.size()), c.samples);
  EXPECT_EQ(t.theta, c.theta_init);
  EXPECT_EQ(t.e[5], t.r[5] - t.r[4]);
}

TEST(TaskLog, ServoBlocksReadAsTheSameSamplesOneAnEvent) {
  // The logger writes blocks of 64 (the last one shorter); ffrig-import one sample an event.
  const RigConfig c = paper_setup();
  ASSERT_NE(c.samples % 64, 0) << "the last block is a partial one";
  const TaskData blocks = task_from_log_bytes(example_file_bytes(c, testing::ServoEvents::kBlocks),
                                              "blocks", c, MessageBounds{});
  const TaskData samples =
      task_from_log_bytes(example_file_bytes(c), "samples", c, MessageBounds{});
  EXPECT_EQ(blocks.r, samples.r);
  EXPECT_EQ(blocks.u, samples.u);
  EXPECT_EQ(blocks.y, samples.y);
  EXPECT_EQ(blocks.e, samples.e);
  EXPECT_EQ(blocks.theta, samples.theta);
}

TEST(TaskLog, AFlippedBitInNThetaIsRefusedByNameWithoutAllocating) {
  const RigConfig c = paper_setup();
  auto bytes = example_file_bytes(c);
  // The first event is the task start: a 28-byte event header, the channel, then its payload;
  // n_theta follows the fingerprint, utime, task, samples, Ts (40), clock_mode (4 + 9),
  // method (4 + 5) and seed (8): payload offset 70.
  const std::size_t payload = 28 + std::string(channel::kTaskStart).size();
  const std::size_t n_theta = payload + 70;
  ASSERT_EQ(bytes[n_theta + 3], 2);  // the paper's two parameters, big-endian
  bytes[n_theta] ^= 0x04;            // bit 26: n_theta = 67108866
  std::string why;
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t allocated = testing::bytes_allocated_by([&] {
    try {
      task_from_log_bytes(bytes, "flipped.lcmlog", c, MessageBounds{});
    } catch (const Error& e) {
      why = e.what();
    }
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(why.find("flipped.lcmlog"), std::string::npos) << why;
  EXPECT_NE(why.find("FFRIG_TASK_START: n_theta = 67108866 exceeds its maximum 64 ([lcm] "
                     "max_n_theta)"),
            std::string::npos)
      << why;
  // The parsed events copy the file (~2 MB, x2 for their buffers): far from n_theta x 8 bytes.
  EXPECT_LT(allocated, 4 * bytes.size() + (1u << 20));
  EXPECT_LT(seconds, 2.0);  // a generous bound on a loaded machine; the issue saw 5.7 s
}

TEST(TaskLog, AFileLargerThanTheLimitIsRefusedBeforeReading) {
  char path[] = "/tmp/ffrig-big-XXXXXX";
  const int fd = ::mkstemp(path);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, 10000), 0);
  ::close(fd);
  try {
    read_file_bytes(path, 4096);
    ADD_FAILURE() << "read a file over the limit";
  } catch (const LogFileError& e) {
    EXPECT_NE(std::string(e.what()).find("10000 bytes, more than the 4096"), std::string::npos);
  }
  ::unlink(path);
}

}  // namespace
}  // namespace ffrig::rig
