#include "ffrig/rig/confined_file.hpp"
#include "ffrig/rig/clocks.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "ffrig/regular_file.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {
namespace {

std::string real_path(const std::string& p) {
  char buf[PATH_MAX];
  return ::realpath(p.c_str(), buf) ? std::string(buf) : std::string();
}

}  // namespace

std::string confinement_folder(const std::string& logger_dir) {
  const std::size_t pct = logger_dir.find('%');
  if (pct == std::string::npos) return logger_dir;
  const std::size_t slash = logger_dir.rfind('/', pct);
  return slash == std::string::npos ? "." : logger_dir.substr(0, slash == 0 ? 1 : slash);
}

std::string outside_folder(const std::string& folder, const std::string& path,
                           std::string* resolved) {
  const std::string root = real_path(folder);
  if (root.empty())
    return fmt::format("the session folder {} cannot be resolved: {}", folder,
                       std::strerror(errno));
  const std::string real = real_path(path);
  if (real.empty()) return fmt::format("cannot be resolved: {}", std::strerror(errno));
  if (resolved) *resolved = real;
  const std::string prefix = root == "/" ? root : root + "/";
  if (real.size() <= prefix.size() || real.compare(0, prefix.size(), prefix) != 0)
    return fmt::format("it is not inside the session folder {} (it resolves to {})", root, real);
  return "";
}

OpenedFile::~OpenedFile() {
  if (fd_ >= 0) ::close(fd_);
}

OpenedFile open_confined_file(const std::string& folder, const std::string& path,
                              const FileReadLimits& limits) {
  auto refuse = [&](const std::string& why) {
    return LogFileError(fmt::format("{}: refused: {}", path, why));
  };
  std::string real;
  if (const std::string why = outside_folder(folder, path, &real); !why.empty()) throw refuse(why);
  // O_NOFOLLOW: the announced path itself must not be a symlink (its target was checked above,
  // but it could be swapped). O_NONBLOCK: opening a FIFO does not wait for a writer.
  struct stat link {};
  if (::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode))
    throw refuse("it is a symbolic link");
  // The one way every program opens a path (regular_file.hpp): O_NONBLOCK for the open, fstat,
  // a regular file or a refusal saying what it is.
  std::optional<RegularFile> file;
  try {
    file.emplace(real, O_NOFOLLOW);
  } catch (const FileError& e) {
    const std::string& why = e.reason();
    throw refuse(why.rfind("is ", 0) == 0 ? "it is not a regular file: it " + why : why);
  }
  const struct stat& st = file->status();
  if (st.st_nlink != 1)
    throw refuse(fmt::format("it has {} hard links (a task file has one)", st.st_nlink));
  if (st.st_size > limits.max_bytes)
    throw refuse(fmt::format("it has {} bytes, more than [tuner] max_file_bytes = {}", st.st_size,
                             limits.max_bytes));
  const auto size = static_cast<std::size_t>(st.st_size);
  return OpenedFile(file->release(), size);  // the descriptor is now the OpenedFile's
}

std::vector<std::uint8_t> read_confined_file(const std::string& folder, const std::string& path,
                                             const FileReadLimits& limits) {
  auto refuse = [&](const std::string& why) {
    return LogFileError(fmt::format("{}: refused: {}", path, why));
  };
  const OpenedFile f = open_confined_file(folder, path, limits);
  const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(limits.timeout_s * 1e9);
  std::vector<std::uint8_t> bytes(f.size());
  std::size_t got = 0;
  constexpr std::size_t kChunk = 1 << 20;
  while (got < bytes.size()) {
    if (limits.cancelled && limits.cancelled()) throw refuse("the read was cancelled");
    if (monotonic_ns() > deadline)
      throw refuse(fmt::format("not read within [tuner] read_timeout = {} s", limits.timeout_s));
    const ssize_t n = ::read(f.fd(), bytes.data() + got, std::min(kChunk, bytes.size() - got));
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw refuse(fmt::format("read failed: {}", std::strerror(errno)));
    }
    if (n == 0) throw refuse(fmt::format("it shrank to {} bytes while read", got));
    got += static_cast<std::size_t>(n);
  }
  return bytes;
}

}  // namespace ffrig::rig
