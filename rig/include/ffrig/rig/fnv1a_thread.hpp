// FNV-1a 64 of a byte stream on a thread of its own: the tuner's checksum of a task file (1.1 MB
// at N = 6000) is one serial chain of multiplications, about as long as everything else it does
// with the file; on this thread it runs beside the parsing, authentication and decoding of the
// same chunk (TaskFileReader). Ranges are hashed one at a time, in the order posted; the caller
// keeps a posted range's bytes unchanged until wait() returns.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>

namespace ffrig::rig {

class Fnv1aThread {
 public:
  Fnv1aThread();  // starts the thread (it sleeps until a range is posted)
  ~Fnv1aThread();
  Fnv1aThread(const Fnv1aThread&) = delete;
  Fnv1aThread& operator=(const Fnv1aThread&) = delete;

  /// A new stream whose hash so far is `h` (fnv1a64(nullptr, 0) for the offset basis). Waits
  /// for a range still being hashed.
  void restart(std::uint64_t h);
  /// Hashes `data[0, size)` next, on the thread. Waits for the range posted before it first.
  void post(const std::uint8_t* data, std::size_t size);
  /// Returns once the posted range is hashed (at once if none is).
  void wait();
  /// The hash of everything posted since restart(); waits for it.
  std::uint64_t value();

 private:
  void run();

  std::mutex mutex_;
  std::condition_variable cv_;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  bool busy_ = false, stop_ = false;
  std::uint64_t hash_ = 0;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace ffrig::rig
