// Shutdown on SIGINT/SIGTERM: the handlers only set a flag that the loops poll.
#pragma once

#include <functional>
#include <thread>

namespace ffrig::rig {

/// Installs SIGINT/SIGTERM handlers that only set a flag.
void install_shutdown_handlers();
bool shutdown_requested();
/// Sets the flag as if a signal had come (e.g. on a fatal error in a handler).
void request_shutdown();

/// Starts `body` on a thread with SIGINT and SIGTERM blocked in it, so that the kernel hands a
/// shutdown signal to a thread that polls the flag between bounded waits (the main loop), not to
/// a helper asleep in a condition-variable wait. (Such a helper took the signal under
/// ThreadSanitizer, whose deferred delivery left ffrig-logger running 30 s after a SIGTERM in
/// the launcher's tests.) The calling thread's mask is restored before this returns.
std::thread start_thread_without_shutdown_signals(std::function<void()> body);

}  // namespace ffrig::rig
