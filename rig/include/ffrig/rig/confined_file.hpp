// How ffrig-tuner --watch opens the task files the bus announces: anyone on the bus can announce
// any path, so only a regular file inside the session folder is read (realpath prefix check,
// opened with O_NOFOLLOW | O_NONBLOCK, fstat: a regular file with one link and a bounded size),
// within a read deadline, stopping early when asked to (a shutdown signal).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ffrig::rig {

/// The folder the tuner confines its reads to, from [logger] dir (or --dir): the path up to its
/// first strftime pattern ("sessions/%Y%m%d-%H%M%S" -> "sessions"), since the logger expands the
/// pattern at its own start.
std::string confinement_folder(const std::string& logger_dir);

/// "" if `path` resolves (realpath, every symlink followed) to something strictly inside
/// `folder` (also resolved); else why not, naming both. Does not open the file. `resolved`
/// receives the resolved path.
std::string outside_folder(const std::string& folder, const std::string& path,
                           std::string* resolved = nullptr);

struct FileReadLimits {
  std::int64_t max_bytes = std::int64_t{256} << 20;  ///< larger files are refused unread
  double timeout_s = 5.0;                            ///< [s] the whole read
  std::function<bool()> cancelled;                   ///< polled between chunks (may be empty)
};

/// The bytes of a regular file inside `folder`. @throws LogFileError "PATH: refused: ..." if it
/// is outside the folder, a symlink, not a regular file (a FIFO, /dev/zero, a folder), has more
/// than one hard link, is larger than max_bytes, or cannot be read within timeout_s (or the read
/// was cancelled). The message never holds anything read from the file.
std::vector<std::uint8_t> read_confined_file(const std::string& folder, const std::string& path,
                                             const FileReadLimits& limits);

/// A file open_confined_file opened: its descriptor (closed with this) and its size.
class OpenedFile {
 public:
  OpenedFile(int fd, std::size_t size) : fd_(fd), size_(size) {}
  ~OpenedFile();
  OpenedFile(const OpenedFile&) = delete;
  OpenedFile& operator=(const OpenedFile&) = delete;
  int fd() const { return fd_; }
  std::size_t size() const { return size_; }

 private:
  int fd_;
  std::size_t size_;
};
/// read_confined_file's checks before it reads (all but the read deadline and cancellation):
/// the file opened for reading, its size at most max_bytes. @throws LogFileError as it does.
OpenedFile open_confined_file(const std::string& folder, const std::string& path,
                              const FileReadLimits& limits);

}  // namespace ffrig::rig
