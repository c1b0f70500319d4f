// The one place the bus side and the page side meet: the latest rendered page state. The bus
// thread only swaps a pointer in (publish: a mutex held for that swap, never while a client
// writes); each browser's thread takes the newest version when it is ready for one, so a slow
// browser skips versions instead of queueing them (its memory: one snapshot it holds), and a
// closed one costs nothing.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

namespace ffrig::view {

class SnapshotSlot {
 public:
  using Snapshot = std::shared_ptr<const std::string>;

  /// The bus side: `json` becomes the newest version. Never waits for a reader.
  void publish(std::string json) {
    auto s = std::make_shared<const std::string>(std::move(json));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      latest_.swap(s);
      ++version_;
    }
    changed_.notify_all();
    // `s` (the previous version) is freed here, outside the lock, unless a reader holds it.
  }

  /// The page side: the newest snapshot once its version is above `seen` (updated), or nullptr
  /// after `timeout` (or once close() was called).
  Snapshot wait_newer(std::uint64_t& seen, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return closed_ || version_ > seen; });
    if (closed_ || version_ <= seen) return nullptr;
    seen = version_;
    return latest_;
  }

  Snapshot latest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_;
  }
  /// The newest snapshot and (in `version`) its version.
  Snapshot latest(std::uint64_t& version) const {
    std::lock_guard<std::mutex> lock(mutex_);
    version = version_;
    return latest_;
  }
  std::uint64_t version() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return version_;
  }
  /// Wakes every waiting reader for good (the server is stopping).
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    changed_.notify_all();
  }
  bool closed() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return closed_;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  Snapshot latest_;
  std::uint64_t version_ = 0;
  bool closed_ = false;
};

}  // namespace ffrig::view
