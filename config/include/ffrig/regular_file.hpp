// How every ffrig program opens a file it reads by path (a config, a task file, a recording to
// import, a session to export): as a regular file or not at all. open(2) with O_NONBLOCK, so
// that a FIFO without a writer does not block the open forever (the flag is cleared after, for
// plain blocking reads); fstat on the descriptor; anything but a regular file is refused with
// what it is ("is a directory", "is a FIFO", "is a character device", ...), where a stream would
// read a directory's size as 9223372036854775807 bytes or /dev/zero as an empty file.
#pragma once

#include <sys/stat.h>

#include <cstdint>
#include <string>
#include <vector>

#include "ffrig/errors.hpp"

namespace ffrig {

/// A path cannot be read as a regular file; what() is "PATH: REASON", reason() the REASON.
class FileError : public IoError {
 public:
  FileError(const std::string& path, const std::string& reason)
      : IoError(path + ": " + reason), reason_(reason) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

/// "is a directory", "is a FIFO", "is a character device", "is a block device", "is a socket",
/// "is a symbolic link" for `mode`'s file type; "" for a regular file.
std::string not_regular_reason(mode_t mode);

/// A regular file open for reading (closed with this object).
class RegularFile {
 public:
  /// Opens `path` read-only (O_CLOEXEC | O_NOCTTY | `extra_flags`, e.g. O_NOFOLLOW).
  /// @throws FileError "PATH: cannot open: ERRNO TEXT", "PATH: is a FIFO", ...
  explicit RegularFile(const std::string& path, int extra_flags = 0);
  ~RegularFile();
  RegularFile(const RegularFile&) = delete;
  RegularFile& operator=(const RegularFile&) = delete;

  int fd() const { return fd_; }
  const struct stat& status() const { return st_; }
  std::int64_t size() const { return static_cast<std::int64_t>(st_.st_size); }
  /// The descriptor, now the caller's to close.
  int release();

  /// Reads the whole file (size() bytes; refused if it is more than `max_bytes`, before
  /// anything is allocated). @throws FileError (too large, a read error, shrank while read)
  std::string read_all(std::int64_t max_bytes);
  std::vector<std::uint8_t> read_all_bytes(std::int64_t max_bytes);

 private:
  void check_size(std::int64_t max_bytes) const;
  void read_exactly(void* out, std::size_t size);

  std::string path_;
  int fd_ = -1;
  struct stat st_ {};
};

/// RegularFile(path).read_all(max_bytes): a config, a recording, a task file.
std::string read_regular_file(const std::string& path, std::int64_t max_bytes);
/// The same as bytes.
std::vector<std::uint8_t> read_regular_file_bytes(const std::string& path, std::int64_t max_bytes);

}  // namespace ffrig
