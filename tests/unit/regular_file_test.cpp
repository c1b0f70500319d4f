// How every program opens a path it reads (regular_file.hpp): a regular file or a refusal that
// says what the path is, at once (a FIFO without a writer does not block the open).
#include "ffrig/regular_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace ffrig {
namespace {

namespace fs = std::filesystem;

std::string refusal(const std::string& path) {
  try {
    read_regular_file(path, 1 << 20);
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": " + e.reason());
    return e.reason();
  }
  return "";
}

TEST(RegularFile, RefusesWhatIsNotARegularFileSayingWhatItIs) {
  char tmpl[] = "/tmp/ffrig-regular-XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const fs::path dir = tmpl;
  const std::string fifo = (dir / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(refusal(fifo), "is a FIFO");  // no writer: the open must not wait for one
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  EXPECT_EQ(refusal(dir.string()), "is a directory");
  EXPECT_EQ(refusal("/dev/zero"), "is a character device");
  EXPECT_NE(refusal((dir / "missing").string()).find("cannot open: No such file"),
            std::string::npos);
  const std::string link = (dir / "link").string();
  fs::create_symlink(fifo, link);
  try {
    RegularFile f(link, O_NOFOLLOW);
    ADD_FAILURE() << "a symbolic link opened with O_NOFOLLOW";
  } catch (const FileError& e) {
    EXPECT_EQ(e.reason(), "is a symbolic link");
  }
  const std::string file = (dir / "file").string();
  std::ofstream(file) << "hello";
  EXPECT_EQ(read_regular_file(file, 5), "hello");
  try {
    read_regular_file(file, 4);
    ADD_FAILURE() << "a file larger than max_bytes was read";
  } catch (const FileError& e) {
    EXPECT_EQ(e.reason(), "5 bytes, more than the 4 it may have");
  }
  // The descriptor blocks again once open (O_NONBLOCK only for the open).
  RegularFile f(file);
  EXPECT_EQ(::fcntl(f.fd(), F_GETFL) & O_NONBLOCK, 0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ffrig
