// The shutdown signals and the helper threads (shutdown.hpp): a thread started with
// start_thread_without_shutdown_signals never takes SIGINT or SIGTERM, so the kernel gives them to
// the loop that polls the flag; its creator's own mask is what it was.
#include <gtest/gtest.h>

#include <pthread.h>
#include <csignal>

#include "ffrig/rig/shutdown.hpp"

namespace {

sigset_t current_mask() {
  sigset_t mask;
  pthread_sigmask(SIG_SETMASK, nullptr, &mask);
  return mask;
}

TEST(ShutdownSignals, AHelperThreadHasBothBlockedAndItsCreatorNeither) {
  const sigset_t before = current_mask();
  ASSERT_EQ(sigismember(&before, SIGTERM), 0);  // gtest's main thread: not blocked
  bool term_blocked = false, int_blocked = false, hup_blocked = true;
  std::thread t = ffrig::rig::start_thread_without_shutdown_signals([&] {
    const sigset_t mask = current_mask();
    term_blocked = sigismember(&mask, SIGTERM) == 1;
    int_blocked = sigismember(&mask, SIGINT) == 1;
    hup_blocked = sigismember(&mask, SIGHUP) == 1;
  });
  t.join();
  EXPECT_TRUE(term_blocked);
  EXPECT_TRUE(int_blocked);
  EXPECT_FALSE(hup_blocked);  // only the two: the thread's other signals are its creator's
  const sigset_t after = current_mask();
  EXPECT_EQ(sigismember(&after, SIGTERM), 0);
  EXPECT_EQ(sigismember(&after, SIGINT), 0);
}

TEST(ShutdownSignals, ACreatorThatBlockedOneKeepsItBlocked) {
  sigset_t usr1;
  sigemptyset(&usr1);
  sigaddset(&usr1, SIGUSR1);
  sigset_t before;
  pthread_sigmask(SIG_BLOCK, &usr1, &before);
  std::thread t = ffrig::rig::start_thread_without_shutdown_signals([] {});
  t.join();
  const sigset_t after = current_mask();
  EXPECT_EQ(sigismember(&after, SIGUSR1), 1);
  EXPECT_EQ(sigismember(&after, SIGTERM), 0);
  pthread_sigmask(SIG_SETMASK, &before, nullptr);
}

}  // namespace
