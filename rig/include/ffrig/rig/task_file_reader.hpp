// The tuner's two ways of reading an announced task file, which give the same TaskData or the
// same refusal (tests/rig_unit/task_file_reader_test.cpp checks one against the other):
//  - read_announced_task_file, the plain reference: the whole file into memory
//    (read_confined_file), its FNV-1a 64 compared with the announcement, then every event
//    checked and decoded (task_from_log_bytes);
//  - TaskFileReader, the tuner's: the file streams through one bounded chunk buffer, its
//    checksum computed as the bytes arrive (on a thread of its own beside the parsing,
//    fnv1a_thread.hpp) and each event's length fields, tag and content checked as it streams
//    (libsodium), into task arrays kept from task to task. Its memory is O(N) doubles and the
//    chunk, not O(file bytes); buffers sized once for the configured N are touched at construction,
//    so a task of that N reads without a page fault or a heap call for its samples (on this kind of
//    machine a page fault costs microseconds).
// Both keep the confinement of confined_file.hpp (regular files inside the session folder,
// O_NOFOLLOW, one link, bounded size, the read timeout and cancellation).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/confined_file.hpp"
#include "ffrig/rig/fnv1a_thread.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig::rig {

/// The reference: the task in the file at `path` (confined to `folder`), whose FNV-1a 64 must
/// be `checksum` (hex64) when one is given. @throws LogFileError (refused, unreadable, checksum
/// differs, not a task file, not authentic), TaskRefused (not usable).
TaskData read_announced_task_file(const std::string& folder, const std::string& path,
                                  const FileReadLimits& limits, const std::string* checksum,
                                  const RigConfig& config, const MessageBounds& bounds,
                                  const AuthSettings* auth);

class TaskFileReader {
 public:
  static constexpr std::size_t kDefaultChunkBytes = std::size_t{64} << 10;

  /// Buffers for tasks of config.samples are allocated and touched here. `chunk_bytes`: the
  /// read buffer (a test passes a few bytes to split every event across reads); an event larger
  /// than it grows it up to that event's size, at most the file's.
  TaskFileReader(const RigConfig& config, const MessageBounds& bounds, const AuthSettings* auth,
                 std::size_t chunk_bytes = kDefaultChunkBytes);

  /// read_announced_task_file's result; the reference stays valid until the next read.
  /// @throws what read_announced_task_file throws, with the same message.
  const TaskData& read(const std::string& folder, const std::string& path,
                       const FileReadLimits& limits, const std::string* checksum);

 private:
  const RigConfig& config_;
  MessageBounds bounds_;
  const AuthSettings* auth_;
  std::vector<std::uint8_t> chunk_;
  TaskFileDecoder decoder_;
  Fnv1aThread checksum_;  // the file's FNV-1a, beside the parsing
  TaskData task_;
};

}  // namespace ffrig::rig
