// Every process's heartbeat on FFRIG_HEARTBEAT_<PROCESS>: a thread with its own publish-only
// LCM instance, so that the loop thread only stores atomics (no lock, no allocation).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include <ffrig_lcm/heartbeat_t.hpp>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {

/// What a process is doing: the code other programs act on (heartbeat_t's state_code constants)
/// and the words people read. Only objects of static storage duration (the constants in
/// `state::` below, or a program's own `static const ProcessState`): the heartbeat keeps a
/// pointer, so that setting a state in the control loop is one atomic store.
struct ProcessState {
  std::int8_t code;
  const char* text;
};

/// The states the rig's processes report (codes from lcmtypes/heartbeat_t.lcm).
namespace state {
using H = ffrig_lcm::heartbeat_t;
inline constexpr ProcessState kStarting{H::STARTING, "starting"};
inline constexpr ProcessState kIdle{H::READY, "idle"};
inline constexpr ProcessState kWatching{H::READY, "watching"};
inline constexpr ProcessState kListening{H::READY, "listening"};
inline constexpr ProcessState kWaitingForProcesses{H::RUNNING, "waiting for processes"};
inline constexpr ProcessState kRunningTask{H::RUNNING, "running task"};
inline constexpr ProcessState kBetweenTasks{H::RUNNING, "between tasks"};
inline constexpr ProcessState kWaitingForTheta{H::RUNNING, "waiting for theta"};
inline constexpr ProcessState kWaitingForPlant{H::RUNNING, "waiting for the plant"};
inline constexpr ProcessState kWaitingForTaskFile{H::RUNNING, "waiting for the task file"};
inline constexpr ProcessState kLoggingTask{H::RUNNING, "logging task"};
inline constexpr ProcessState kAssembling{H::RUNNING, "assembling a task"};
inline constexpr ProcessState kEstimating{H::RUNNING, "estimating"};
inline constexpr ProcessState kSessionDone{H::SESSION_DONE, "session done"};
inline constexpr ProcessState kSessionStopped{H::SESSION_STOPPED, "session stopped"};
inline constexpr ProcessState kNoProcesses{H::FAILED, "failed: processes missing"};
inline constexpr ProcessState kStopped{H::STOPPED, "stopped"};
}  // namespace state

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

  /// Loop-safe setters (atomics). `state` must outlive the heartbeat (see ProcessState).
  void set_state(const ProcessState& state) { state_.store(&state, std::memory_order_relaxed); }
  const ProcessState& state() const { return *state_.load(std::memory_order_relaxed); }
  void set_task(std::int64_t task) { task_.store(task, std::memory_order_relaxed); }
  std::int64_t task() const { return task_.load(std::memory_order_relaxed); }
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
  std::atomic<const ProcessState*> state_{&state::kStarting};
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
