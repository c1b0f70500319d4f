#include "ffrig/rig/fnv1a_thread.hpp"
#include "ffrig/rig/fnv1a.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {

Fnv1aThread::Fnv1aThread() : thread_(start_thread_without_shutdown_signals([this] { run(); })) {}

Fnv1aThread::~Fnv1aThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void Fnv1aThread::restart(std::uint64_t h) {
  wait();
  std::lock_guard<std::mutex> lock(mutex_);
  hash_ = h;
}

void Fnv1aThread::post(const std::uint8_t* data, std::size_t size) {
  wait();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    data_ = data;
    size_ = size;
    busy_ = true;
  }
  cv_.notify_all();
}

void Fnv1aThread::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !busy_; });
}

std::uint64_t Fnv1aThread::value() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return !busy_; });
  return hash_;
}

void Fnv1aThread::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    cv_.wait(lock, [this] { return busy_ || stop_; });
    if (stop_) return;
    const std::uint8_t* data = data_;
    const std::size_t size = size_;
    std::uint64_t h = hash_;
    lock.unlock();  // the range is the caller's to keep unchanged until wait()
    h = fnv1a64(data, size, h);
    lock.lock();
    hash_ = h;
    busy_ = false;
    cv_.notify_all();
  }
}

}  // namespace ffrig::rig
