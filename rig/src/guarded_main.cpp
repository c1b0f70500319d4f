#include "ffrig/rig/guarded_main.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <exception>

namespace ffrig::rig {

namespace {
// A FILE* over a file descriptor whose writes never fail: what cannot be written (a full disk,
// stderr on /dev/full, a closed pipe) is dropped. fmt::print throws on a failing stream, and a
// process must not die because its diagnostics cannot be written.
ssize_t write_dropping_errors(void* cookie, const char* buf, size_t size) {
  const int fd = static_cast<int>(reinterpret_cast<std::intptr_t>(cookie));
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, buf + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  return static_cast<ssize_t>(size);
}

FILE* never_failing(int fd, int buffering) {
  cookie_io_functions_t io{};
  io.write = write_dropping_errors;
  FILE* f = fopencookie(reinterpret_cast<void*>(static_cast<std::intptr_t>(fd)), "w", io);
  if (f) setvbuf(f, nullptr, buffering, BUFSIZ);
  return f;
}
}  // namespace

int guarded_main(const char* process, int (*body)(int, char**), int argc, char** argv) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (FILE* f = never_failing(STDOUT_FILENO, _IOLBF)) stdout = f;
  if (FILE* f = never_failing(STDERR_FILENO, _IOLBF)) stderr = f;
  try {
    return body(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", process, e.what());
    return 2;
  }
}

}  // namespace ffrig::rig
