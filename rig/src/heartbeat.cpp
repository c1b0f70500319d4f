#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/clocks.hpp"

#include <unistd.h>
#include <ffrig_lcm/heartbeat_t.hpp>

#include <chrono>
#include <cstdio>

#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {

Heartbeat::Heartbeat(const std::string& url, const std::string& process, double period_s,
                     const AuthSettings& auth)
    : process_("ffrig-" + process),
      channel_(heartbeat_channel(process)),
      url_(url),
      period_s_(period_s),
      signer_(auth) {
  lcm_ = open_bus(url).release();
}

Heartbeat::~Heartbeat() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  delete static_cast<lcm::LCM*>(lcm_);
}

void Heartbeat::start() {
  publish();
  thread_ = start_thread_without_shutdown_signals([this] { run(); });
}

void Heartbeat::beat_now() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    beat_requested_ = true;
  }
  wake_.notify_all();
}

void Heartbeat::set_last_error(const std::string& error) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_error_ = error;
  refusal_is_last_ = false;
}

void Heartbeat::note_refusal(std::int64_t refused, const char* what) noexcept {
  decode_errors_.fetch_add(1, std::memory_order_relaxed);
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  std::snprintf(refusal_, sizeof refusal_, "%lld messages refused by authentication; last: %s",
                static_cast<long long>(refused), what);
  refusal_is_last_ = true;
}

void Heartbeat::run() {
  const auto period = std::chrono::duration<double>(period_s_);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, period, [this] { return stop_ || beat_requested_; });
    if (stop_) break;
    beat_requested_ = false;
    lock.unlock();
    publish();
    lock.lock();
  }
  // One last beat as the process ends: its final state ("session done", say) reaches the
  // listeners even when beat_now() came just before the destructor.
  lock.unlock();
  publish();
}

void Heartbeat::publish() {
  ffrig_lcm::heartbeat_t m{};
  m.utime = utime_now();
  m.process = process_;
  m.pid = static_cast<int32_t>(getpid());
  m.seq = seq_.fetch_add(1);
  const ProcessState* state = state_.load(std::memory_order_relaxed);
  m.state = state->text;
  m.state_code = state->code;
  m.task = task_.load(std::memory_order_relaxed);
  m.received = received_.load(std::memory_order_relaxed);
  m.decode_errors = decode_errors_.load(std::memory_order_relaxed);
  m.lost = lost_.load(std::memory_order_relaxed);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    m.last_error = refusal_is_last_ ? std::string(refusal_) : last_error_;
  }
  signer_.publish(*static_cast<lcm::LCM*>(lcm_), channel_.c_str(), m);
}

}  // namespace ffrig::rig
