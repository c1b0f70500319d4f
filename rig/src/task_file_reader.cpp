#include "ffrig/rig/task_file_reader.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/fnv1a.hpp"
#include "ffrig/rig/settings.hpp"

#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <utility>

namespace ffrig::rig {
namespace {

LogFileError checksum_differs(const std::string& path) {
  return LogFileError(fmt::format(
      "{}: its FNV-1a checksum differs from the one the logger announced (file changed or "
      "damaged)",
      path));
}

}  // namespace

TaskData read_announced_task_file(const std::string& folder, const std::string& path,
                                  const FileReadLimits& limits, const std::string* checksum,
                                  const RigConfig& config, const MessageBounds& bounds,
                                  const AuthSettings* auth) {
  const std::vector<std::uint8_t> bytes = read_confined_file(folder, path, limits);
  if (checksum && hex64(fnv1a64(bytes.data(), bytes.size())) != *checksum)
    throw checksum_differs(path);
  return task_from_log_bytes(bytes, path, config, bounds, auth);
}

TaskFileReader::TaskFileReader(const RigConfig& config, const MessageBounds& bounds,
                               const AuthSettings* auth, std::size_t chunk_bytes)
    : config_(config),
      bounds_(bounds),
      auth_(auth),
      chunk_(std::max<std::size_t>(chunk_bytes, 1)),  // value-initialised: touched
      decoder_(bounds, auth) {
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(
      0, std::min<std::int64_t>(static_cast<std::int64_t>(config.samples), bounds.max_samples)));
  decoder_.reserve(n);
  for (auto* v : {&task_.r, &task_.u, &task_.y, &task_.e}) v->assign(n, 0.0);
}

const TaskData& TaskFileReader::read(const std::string& folder, const std::string& path,
                                     const FileReadLimits& limits, const std::string* checksum) {
  const OpenedFile opened = open_confined_file(folder, path, limits);
  const std::size_t total = opened.size();
  const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(limits.timeout_s * 1e9);
  decoder_.restart(path);
  // The checksum runs on its own thread over each range as it is read, beside the parsing of
  // that range; the chunk is written again only after it is done with it (and on every way out).
  checksum_.restart(fnv1a64(nullptr, 0));
  struct WaitForChecksum {
    Fnv1aThread& thread;
    ~WaitForChecksum() { thread.wait(); }
  } wait_for_checksum{checksum_};
  // The first problem of the file's content. Kept until the whole file is read: the reference
  // refuses for a read error first, then for the checksum, then for the content.
  std::optional<LogFileError> content_error;
  std::size_t read_bytes = 0;  // of the file, into the chunk so far
  std::size_t begin = 0;       // chunk_[begin, end): read, not yet parsed
  std::size_t end = 0;
  std::size_t offset = 0;  // the file offset of chunk_[begin]
  std::size_t events = 0;
  std::size_t need = 0;  // bytes of the event at `offset`, once its header is read (0: not yet)
  auto parse = [&] {
    while (begin < end || offset < total) {
      const std::size_t have = end - begin;
      const std::size_t left = total - offset;
      // The header's checks need its 28 bytes, or all the file has left if fewer.
      if (have < std::min(left, kLogEventHeaderBytes)) return;
      LogEventView e;
      need = log_event_at(chunk_.data() + begin, offset, total, events, path, e);
      if (have < need) return;
      decoder_.event(e);
      ++events;
      begin += need;
      offset += need;
      need = 0;
    }
  };
  while (read_bytes < total) {
    if (limits.cancelled && limits.cancelled())
      throw LogFileError(fmt::format("{}: refused: the read was cancelled", path));
    if (monotonic_ns() > deadline)
      throw LogFileError(fmt::format("{}: refused: not read within [tuner] read_timeout = {} s",
                                     path, limits.timeout_s));
    checksum_.wait();  // before the chunk's bytes move or are read over
    // Room after the unparsed bytes: move them to the front; an event larger than the chunk
    // grows it to that event (bounded by the file's size, itself bounded by max_bytes).
    if (begin > 0) {
      std::memmove(chunk_.data(), chunk_.data() + begin, end - begin);
      end -= begin;
      begin = 0;
    }
    if (end == chunk_.size()) chunk_.resize(std::max(need, chunk_.size() + 1));
    const ssize_t n =
        ::read(opened.fd(), chunk_.data() + end, std::min(chunk_.size() - end, total - read_bytes));
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw LogFileError(fmt::format("{}: refused: read failed: {}", path, std::strerror(errno)));
    }
    if (n == 0)
      throw LogFileError(
          fmt::format("{}: refused: it shrank to {} bytes while read", path, read_bytes));
    checksum_.post(chunk_.data() + end, static_cast<std::size_t>(n));
    end += static_cast<std::size_t>(n);
    read_bytes += static_cast<std::size_t>(n);
    if (content_error) {
      begin = end = 0;  // only the checksum is still computed
      continue;
    }
    try {
      parse();
    } catch (const LogFileError& e) {
      content_error = e;
      begin = end = 0;
    }
  }
  if (checksum && hex64(checksum_.value()) != *checksum) throw checksum_differs(path);
  if (total == 0) throw LogFileError(fmt::format("{}: the file is empty", path));
  if (content_error) throw *content_error;
  decoder_.take(config_, task_);
  return task_;
}

}  // namespace ffrig::rig
