// An LCM log file made, not recorded: event n gets eventnum n and the timestamp n ms, each
// message sealed by a Signer if one is given. The task files of write_task_log (the Python
// module) and of the tests are written with it; the logger records real times itself.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {

class NumberedLog {
 public:
  /// @param signer seals every event (nullptr: the bare LCM encodings); outlives this object
  /// @throws LogFileError if `path` cannot be written
  NumberedLog(const std::string& path, Signer* signer)
      : path_(path), log_(path, "w"), signer_(signer) {
    if (!log_.good()) throw LogFileError(path + ": cannot write");
  }

  /// `m`'s LCM encoding, with its trailer if there is a signer.
  template <class Message>
  std::vector<std::uint8_t> encoded(const char* channel, const Message& m) {
    const auto size = static_cast<std::size_t>(m.getEncodedSize());
    std::vector<std::uint8_t> bytes(size + (signer_ ? kTrailerBytes : 0));
    m.encode(bytes.data(), 0, static_cast<int>(size));
    if (signer_) bytes.resize(signer_->seal(channel, bytes.data(), size, bytes.size()));
    return bytes;
  }

  /// Appends `bytes` as the next event. @throws LogFileError if the write fails.
  void put_bytes(const char* channel, std::vector<std::uint8_t> bytes) {
    lcm::LogEvent ev{};
    ev.eventnum = events_;
    ev.timestamp = 1000 * events_++;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(bytes.size());
    ev.data = bytes.data();
    if (log_.writeEvent(&ev) != 0) throw LogFileError(path_ + ": cannot write");
  }

  template <class Message>
  void put(const char* channel, const Message& m) {
    put_bytes(channel, encoded(channel, m));
  }

 private:
  std::string path_;
  lcm::LogFile log_;
  Signer* signer_;
  std::int64_t events_ = 0;
};

}  // namespace ffrig::rig
