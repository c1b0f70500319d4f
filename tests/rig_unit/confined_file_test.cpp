// The tuner's confined file access without a network (issue 12): only regular files inside the
// session folder are read; what is refused is named and nothing of its content is echoed.
#include "ffrig/rig/confined_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "ffrig/rig/task_log.hpp"
#include "temp_folder.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

class ConfinedFile : public ::testing::Test {
 protected:
  void SetUp() override {
    session_ = base_ / "session";
    fs::create_directories(session_);
    write(session_ / "task_0000.lcmlog", "task bytes");
    write(base_ / "outside.lcmlog", "secret");
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  std::string refusal(const fs::path& p, FileReadLimits limits = {}) {
    try {
      read_confined_file(session_.string(), p.string(), limits);
    } catch (const LogFileError& e) {
      return e.what();
    }
    return "";
  }
  test::TempFolder folder_{"ffrig-confined"};
  const fs::path& base_ = folder_.path();
  fs::path session_;
};

TEST_F(ConfinedFile, ReadsARegularFileInsideTheFolder) {
  const auto b =
      read_confined_file(session_.string(), (session_ / "task_0000.lcmlog").string(), {});
  EXPECT_EQ(std::string(b.begin(), b.end()), "task bytes");
}

TEST_F(ConfinedFile, RefusesPathsOutsideTheFolder) {
  const std::string why = refusal(base_ / "outside.lcmlog");
  EXPECT_NE(why.find("outside.lcmlog: refused: it is not inside the session folder"),
            std::string::npos)
      << why;
  EXPECT_NE(refusal(session_ / ".." / "outside.lcmlog").find("not inside the session folder"),
            std::string::npos);
  EXPECT_NE(refusal("/etc/passwd").find("/etc/passwd: refused: it is not inside"),
            std::string::npos);
  EXPECT_NE(refusal(session_).find("not inside"), std::string::npos);  // the folder itself
  // A sibling folder whose name starts with the session's is not inside it.
  fs::create_directories(base_ / "session2");
  write(base_ / "session2" / "t.lcmlog", "x");
  EXPECT_NE(refusal(base_ / "session2" / "t.lcmlog").find("not inside"), std::string::npos);
}

TEST_F(ConfinedFile, RefusesSymlinksEvenToFilesInside) {
  fs::create_symlink(base_ / "outside.lcmlog", session_ / "out.lcmlog");
  EXPECT_NE(refusal(session_ / "out.lcmlog").find("not inside"), std::string::npos);
  fs::create_symlink(session_ / "task_0000.lcmlog", session_ / "in.lcmlog");
  EXPECT_NE(refusal(session_ / "in.lcmlog").find("refused: it is a symbolic link"),
            std::string::npos);
}

TEST_F(ConfinedFile, RefusesFifosDevicesHardLinksAndLargeFiles) {
  ASSERT_EQ(::mkfifo((session_ / "fifo.lcmlog").c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(refusal(session_ / "fifo.lcmlog").find("refused: it is not a regular file"),
            std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));  // no writer: no wait
  fs::create_directories(session_ / "dir.lcmlog");
  EXPECT_NE(refusal(session_ / "dir.lcmlog").find("not a regular file"), std::string::npos);
  fs::create_hard_link(session_ / "task_0000.lcmlog", session_ / "link.lcmlog");
  EXPECT_NE(refusal(session_ / "link.lcmlog").find("has 2 hard links"), std::string::npos);
  fs::remove(session_ / "link.lcmlog");
  write(session_ / "big.lcmlog", std::string(5000, 'x'));
  FileReadLimits small;
  small.max_bytes = 4096;
  EXPECT_NE(refusal(session_ / "big.lcmlog", small)
                .find("it has 5000 bytes, more than [tuner] max_file_bytes = 4096"),
            std::string::npos);
}

TEST_F(ConfinedFile, DevZeroIsRefusedWhenItIsTheFolder) {
  // Even with "/dev" as the folder, a character device is not a regular file.
  try {
    read_confined_file("/dev", "/dev/zero", {});
    FAIL() << "read /dev/zero";
  } catch (const LogFileError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero: refused: it is not a regular file"),
              std::string::npos);
  }
}

TEST_F(ConfinedFile, ACancelledReadStops) {
  FileReadLimits l;
  l.cancelled = [] { return true; };
  EXPECT_NE(refusal(session_ / "task_0000.lcmlog", l).find("the read was cancelled"),
            std::string::npos);
}

TEST(ConfinementFolder, IsTheLoggerDirUpToItsFirstPattern) {
  EXPECT_EQ(confinement_folder("sessions/%Y%m%d-%H%M%S"), "sessions");
  EXPECT_EQ(confinement_folder("/data/rig/%Y/%m%d"), "/data/rig");
  EXPECT_EQ(confinement_folder("/data/run1"), "/data/run1");
  EXPECT_EQ(confinement_folder("%Y%m%d"), ".");
  EXPECT_EQ(confinement_folder("/%Y"), "/");
}

}  // namespace
}  // namespace ffrig::rig
