#include "ffrig/rig/shutdown.hpp"

#include <pthread.h>
#include <atomic>
#include <csignal>

namespace ffrig::rig {

namespace {
// Written by a handler on whichever thread took the signal and read by the loops on another: an
// atomic (lock-free, so async-signal-safe), not a volatile sig_atomic_t, which is only defined
// for a handler and a reader on one thread (ThreadSanitizer reports it as a race).
std::atomic<int> g_shutdown{0};
static_assert(std::atomic<int>::is_always_lock_free, "a lock-free flag for a signal handler");
extern "C" void on_signal(int) { g_shutdown.store(1, std::memory_order_relaxed); }

sigset_t shutdown_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

void install_shutdown_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking calls return EINTR and the loop sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool shutdown_requested() { return g_shutdown.load(std::memory_order_relaxed) != 0; }
void request_shutdown() { g_shutdown.store(1, std::memory_order_relaxed); }

std::thread start_thread_without_shutdown_signals(std::function<void()> body) {
  // A new thread inherits its creator's mask: block the two for the creation only.
  const sigset_t blocked = shutdown_signals();
  sigset_t previous;
  pthread_sigmask(SIG_BLOCK, &blocked, &previous);
  struct Restore {
    const sigset_t& mask;
    ~Restore() { pthread_sigmask(SIG_SETMASK, &mask, nullptr); }
  } restore{previous};
  return std::thread(std::move(body));
}

}  // namespace ffrig::rig
