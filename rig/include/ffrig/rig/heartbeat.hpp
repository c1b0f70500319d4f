// Every process's heartbeat on FFRIG_HEARTBEAT_<PROCESS>: a thread with its own publish-only
// LCM instance, so that the loop thread only stores atomics (no lock, no allocation).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {

class Heartbeat {
 public:
  /// @param process "plant", "controller", "logger" or "tuner"
  /// @param auth signs the beats (their own sender id)
  /// @throws BusError if the bus cannot be opened.
  Heartbeat(const std::string& url, const std::string& process, double period_s,
            const AuthSettings& auth);
  ~Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;

  /// Starts beating (the first beat at once: "I am subscribed and ready").
  void start();
  /// Publishes a beat now (e.g. after a state change), from any thread.
  void beat_now();

  /// Loop-safe setters (atomics). `state` must be a string literal.
  void set_state(const char* state) { state_.store(state, std::memory_order_relaxed); }
  void set_task(std::int64_t task) { task_.store(task, std::memory_order_relaxed); }
  void count_received(std::int64_t n = 1) { received_.fetch_add(n, std::memory_order_relaxed); }
  void count_decode_error() { decode_errors_.fetch_add(1, std::memory_order_relaxed); }
  void count_lost(std::int64_t n) { lost_.fetch_add(n, std::memory_order_relaxed); }
  std::int64_t decode_errors() const { return decode_errors_.load(); }
  std::int64_t lost() const { return lost_.load(); }
  /// Not for the loop: takes a lock and copies the text.
  void set_last_error(const std::string& error);
  /// A message refused by authentication (Verifier): counted as a decode error, and `what`
  /// becomes the last error as "N messages refused ...; last: WHAT". Loop-safe: no allocation,
  /// and the text is skipped rather than waited for if the lock is taken.
  void note_refusal(std::int64_t refused, const char* what) noexcept;

 private:
  void run();
  void publish();

  std::string process_;
  std::string channel_;
  std::string url_;
  double period_s_;
  std::atomic<const char*> state_{"starting"};
  std::atomic<std::int64_t> task_{-1}, received_{0}, decode_errors_{0}, lost_{0}, seq_{0};
  std::mutex mutex_;  // last_error_, wake-ups, the LCM instance
  std::condition_variable wake_;
  bool stop_ = false, beat_requested_ = false;
  std::string last_error_;
  char refusal_[320] = "";        // the last note_refusal text, under mutex_
  bool refusal_is_last_ = false;  // it is newer than last_error_
  Signer signer_;
  void* lcm_ = nullptr;  // lcm::LCM*, kept out of this header
  std::thread thread_;
};

}  // namespace ffrig::rig
