// The tuner's streaming task-file reader against the plain reference (task_file_reader.hpp): on
// real task files (sealed as on an authenticated bus), split into reads of every size, and on
// damaged ones (truncated, a byte changed anywhere, a wrong checksum), the same TaskData or the
// same refusal; a reader reused for many tasks holds nothing of an earlier one; its heap use
// for a task does not grow with the file.
#include "ffrig/rig/task_file_reader.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/fnv1a.hpp"
#include "ffrig/rig/settings.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../node_unit/sealed_task_file.hpp"
#include "allocated_bytes.hpp"
#include "example_task.hpp"
#include "temp_folder.hpp"
#include "test_auth.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

// What a read gave: the task's data, or the refusal's type and message.
struct Outcome {
  std::string refusal;  // "" for a task
  TaskData task;
};

bool same(const TaskData& a, const TaskData& b) {
  return a.task == b.task && a.theta == b.theta && a.r == b.r && a.u == b.u && a.y == b.y &&
         a.e == b.e;
}

template <class Read>
Outcome outcome_of(Read read) {
  Outcome o;
  try {
    o.task = read();
  } catch (const TaskRefused& e) {
    o.refusal = std::string("TaskRefused: ") + e.what();
  } catch (const LogFileError& e) {
    o.refusal = std::string("LogFileError: ") + e.what();
  }
  return o;
}

class TaskFileReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (std::int64_t task = 0; task < 2; ++task) {
      paths_.push_back((dir_ / fmt::format("task_{:04d}.lcmlog", task)).string());
      test::write_sealed_task_file(paths_.back(), testing::example_task(config_, task), auth_);
    }
    std::ifstream in(paths_[0], std::ios::binary);
    original_.assign(std::istreambuf_iterator<char>(in), {});
  }

  std::string write_variant(const std::vector<std::uint8_t>& bytes) {
    const std::string p = (dir_ / "variant.lcmlog").string();
    std::ofstream(p, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    return p;
  }
  Outcome reference(const std::string& path, const std::string* checksum) const {
    return outcome_of([&] {
      return read_announced_task_file(dir_.string(), path, {}, checksum, config_, bounds_, &auth_);
    });
  }
  static Outcome streamed(TaskFileReader& reader, const std::string& folder,
                          const std::string& path, const std::string* checksum) {
    return outcome_of([&] { return reader.read(folder, path, {}, checksum); });
  }
  // The reader (fresh, and reused after a good task) and the reference agree on `bytes`, with
  // the checksum of the bytes themselves and with the checksum of the intact file.
  void expect_same_outcome(const std::vector<std::uint8_t>& bytes, const std::string& what) {
    const std::string p = write_variant(bytes);
    const std::string own = hex64(fnv1a64(bytes.data(), bytes.size()));
    const std::string intact = hex64(fnv1a64(original_.data(), original_.size()));
    for (const std::string* checksum : {&own, &intact, static_cast<const std::string*>(nullptr)}) {
      const Outcome ref = reference(p, checksum);
      for (const std::size_t chunk : {std::size_t{4099}, TaskFileReader::kDefaultChunkBytes}) {
        TaskFileReader reader(config_, bounds_, &auth_, chunk);
        const Outcome got = streamed(reader, dir_.string(), p, checksum);
        EXPECT_EQ(got.refusal, ref.refusal) << what << ", chunk " << chunk;
        if (ref.refusal.empty()) {
          EXPECT_TRUE(same(got.task, ref.task)) << what;
        }
        // Reused: a good task first, then the variant.
        ASSERT_EQ(streamed(reused_, dir_.string(), paths_[1], nullptr).refusal, "");
        const Outcome again = streamed(reused_, dir_.string(), p, checksum);
        EXPECT_EQ(again.refusal, ref.refusal) << what << ", reused reader";
        if (ref.refusal.empty()) {
          EXPECT_TRUE(same(again.task, ref.task)) << what;
        }
      }
    }
  }

  static RigConfig small_paper_setup() {
    RigConfig c = paper_setup();
    c.samples = 2000;  // 1 s (the reference ends at 0.92 s); each damaged variant is read 21 times
    return c;
  }
  RigConfig config_ = small_paper_setup();
  MessageBounds bounds_;
  AuthSettings auth_ = test::test_auth();
  test::TempFolder folder_{"ffrig-reader"};
  const fs::path& dir_ = folder_.path();
  std::vector<std::string> paths_;
  std::vector<std::uint8_t> original_;
  TaskFileReader reused_{config_, bounds_, &auth_};
};

TEST_F(TaskFileReaderTest, GivesTheReferencesTaskForEveryReadSize) {
  const std::string checksum = hex64(fnv1a64(original_.data(), original_.size()));
  const Outcome ref = reference(paths_[0], &checksum);
  ASSERT_EQ(ref.refusal, "");
  ASSERT_EQ(static_cast<long>(ref.task.r.size()), config_.samples);
  // Independent of the reference: the example task's values (y = r delayed by one sample).
  EXPECT_EQ(ref.task.y[7], ref.task.r[6]);
  // 1 byte (every field split across reads), sizes that split the header, the channel and the
  // payload at different places, one smaller than the task start event, the default.
  for (const std::size_t chunk : {1, 5, 28, 29, 100, 1000, 4096, 1 << 16, 1 << 22}) {
    TaskFileReader reader(config_, bounds_, &auth_, chunk);
    const Outcome got = streamed(reader, dir_.string(), paths_[0], &checksum);
    EXPECT_EQ(got.refusal, "") << "chunk " << chunk;
    EXPECT_TRUE(same(got.task, ref.task)) << "chunk " << chunk;
  }
}

TEST_F(TaskFileReaderTest, AReusedReaderGivesEachTaskItsOwnData) {
  const Outcome first = reference(paths_[0], nullptr), second = reference(paths_[1], nullptr);
  ASSERT_EQ(first.refusal, "");
  ASSERT_EQ(second.task.task, 1);
  for (int round = 0; round < 3; ++round) {
    EXPECT_TRUE(same(reused_.read(dir_.string(), paths_[0], {}, nullptr), first.task));
    EXPECT_TRUE(same(reused_.read(dir_.string(), paths_[1], {}, nullptr), second.task));
  }
}

TEST_F(TaskFileReaderTest, TruncatedFilesAreRefusedAsTheReferenceRefusesThem) {
  // The first event's header, channel and payload, the second's, the middle, the last bytes.
  const std::size_t first = 28 + std::string(channel::kTaskStart).size();
  for (const std::size_t keep :
       {std::size_t{0}, std::size_t{1}, std::size_t{27}, std::size_t{28}, std::size_t{29}, first,
        first + 10, original_.size() / 2, original_.size() / 2 + 1, original_.size() - 65,
        original_.size() - 1}) {
    expect_same_outcome({original_.begin(), original_.begin() + static_cast<long>(keep)},
                        fmt::format("first {} bytes", keep));
  }
}

TEST_F(TaskFileReaderTest, AChangedByteAnywhereIsRefusedAsTheReferenceRefusesIt) {
  // Offsets spread over the whole file (a prime stride), and each field of the first two
  // events' headers (sync word, eventnum, timestamp, channel length, data length).
  std::vector<std::size_t> offsets;
  for (std::size_t at = 3; at < original_.size(); at += 49999) offsets.push_back(at);
  for (const std::size_t at : {0, 5, 13, 22, 26, 30, 27 + 2}) offsets.push_back(at);
  for (const std::size_t at : offsets) {
    for (const std::uint8_t mask : {0x01, 0x80}) {
      std::vector<std::uint8_t> bytes = original_;
      bytes[at] ^= mask;
      expect_same_outcome(bytes, fmt::format("byte {} ^ {:#x}", at, mask));
    }
  }
}

TEST_F(TaskFileReaderTest, ConfinementAndLimitsRefuseAsTheReferenceDoes) {
  TaskFileReader reader(config_, bounds_, &auth_);
  // Outside the folder: the folder is a subfolder that does not hold the file.
  const fs::path inner = dir_ / "inner";
  fs::create_directories(inner);
  const Outcome ref = outcome_of([&] {
    return read_announced_task_file(inner.string(), paths_[0], {}, nullptr, config_, bounds_,
                                    &auth_);
  });
  EXPECT_NE(ref.refusal.find("not inside the session folder"), std::string::npos) << ref.refusal;
  EXPECT_EQ(streamed(reader, inner.string(), paths_[0], nullptr).refusal, ref.refusal);
  // Over the size limit, and a read cancelled at once.
  FileReadLimits small;
  small.max_bytes = 1000;
  FileReadLimits cancelled;
  cancelled.cancelled = [] { return true; };
  for (const FileReadLimits& limits : {small, cancelled}) {
    const Outcome r = outcome_of([&] {
      return read_announced_task_file(dir_.string(), paths_[0], limits, nullptr, config_, bounds_,
                                      &auth_);
    });
    EXPECT_NE(r.refusal.find("refused"), std::string::npos) << r.refusal;
    EXPECT_EQ(
        outcome_of([&] { return reader.read(dir_.string(), paths_[0], limits, nullptr); }).refusal,
        r.refusal);
  }
}

TEST_F(TaskFileReaderTest, ATaskOfTheConfiguredSizeIsReadWithoutHeapForItsSamples) {
  ASSERT_EQ(reused_.read(dir_.string(), paths_[0], {}, nullptr).task, 0);
  const std::size_t reference_bytes = testing::bytes_allocated_by([&] {
    read_announced_task_file(dir_.string(), paths_[1], {}, nullptr, config_, bounds_, &auth_);
  });
  const std::size_t reader_bytes =
      testing::bytes_allocated_by([&] { reused_.read(dir_.string(), paths_[1], {}, nullptr); });
  // The reference holds the whole file and the task's four signals; the reader only what one
  // task start decodes into (theta, the basis, strings: a few kB for the paper's config).
  EXPECT_GE(reference_bytes, original_.size());
  EXPECT_LT(reader_bytes, 16u << 10) << "the reference allocated " << reference_bytes;
}

}  // namespace
}  // namespace ffrig::rig
