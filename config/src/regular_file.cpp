#include "ffrig/regular_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>

namespace ffrig {

std::string not_regular_reason(mode_t mode) {
  if (S_ISREG(mode)) return "";
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISFIFO(mode)) return "is a FIFO";
  if (S_ISCHR(mode)) return "is a character device";
  if (S_ISBLK(mode)) return "is a block device";
  if (S_ISSOCK(mode)) return "is a socket";
  if (S_ISLNK(mode)) return "is a symbolic link";
  return "is not a regular file";
}

RegularFile::RegularFile(const std::string& path, int extra_flags) : path_(path) {
  // O_NONBLOCK: a FIFO's open would otherwise wait for a writer, forever.
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY | extra_flags);
  if (fd_ < 0) {
    // O_NOFOLLOW on a symbolic link fails with ELOOP: say what it is.
    if (errno == ELOOP && (extra_flags & O_NOFOLLOW)) throw FileError(path, "is a symbolic link");
    throw FileError(path, fmt::format("cannot open: {}", std::strerror(errno)));
  }
  const auto fail = [&](const std::string& why) {
    ::close(fd_);
    fd_ = -1;
    return FileError(path, why);
  };
  if (::fstat(fd_, &st_) != 0) throw fail(fmt::format("cannot stat: {}", std::strerror(errno)));
  if (const std::string why = not_regular_reason(st_.st_mode); !why.empty()) throw fail(why);
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK) != 0)
    throw fail(fmt::format("cannot clear O_NONBLOCK: {}", std::strerror(errno)));
}

RegularFile::~RegularFile() {
  if (fd_ >= 0) ::close(fd_);
}

int RegularFile::release() {
  const int fd = fd_;
  fd_ = -1;
  return fd;
}

void RegularFile::read_exactly(void* out, std::size_t size) {
  auto* p = static_cast<char*>(out);
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd_, p + got, size - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw FileError(path_, fmt::format("cannot read: {}", std::strerror(errno)));
    if (n == 0) throw FileError(path_, fmt::format("it shrank to {} bytes while read", got));
    got += static_cast<std::size_t>(n);
  }
}

void RegularFile::check_size(std::int64_t max_bytes) const {
  if (size() > max_bytes)
    throw FileError(path_,
                    fmt::format("{} bytes, more than the {} it may have", size(), max_bytes));
}

std::string RegularFile::read_all(std::int64_t max_bytes) {
  check_size(max_bytes);
  std::string bytes(static_cast<std::size_t>(size()), '\0');
  read_exactly(bytes.data(), bytes.size());
  return bytes;
}

std::vector<std::uint8_t> RegularFile::read_all_bytes(std::int64_t max_bytes) {
  check_size(max_bytes);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size()));
  read_exactly(bytes.data(), bytes.size());
  return bytes;
}

std::string read_regular_file(const std::string& path, std::int64_t max_bytes) {
  return RegularFile(path).read_all(max_bytes);
}

std::vector<std::uint8_t> read_regular_file_bytes(const std::string& path, std::int64_t max_bytes) {
  return RegularFile(path).read_all_bytes(max_bytes);
}

}  // namespace ffrig
