#include "ffrig/rig/shutdown.hpp"

#include <csignal>

namespace ffrig::rig {

namespace {
volatile std::sig_atomic_t g_shutdown = 0;
extern "C" void on_signal(int) { g_shutdown = 1; }
}  // namespace

void install_shutdown_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking calls return EINTR and the loop sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool shutdown_requested() { return g_shutdown != 0; }
void request_shutdown() { g_shutdown = 1; }

}  // namespace ffrig::rig
