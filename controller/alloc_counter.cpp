#include "alloc_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>

// Is malloc the sanitizer's? (GCC defines __SANITIZE_*; clang answers __has_feature.)
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FFRIG_SANITIZER_OWNS_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define FFRIG_SANITIZER_OWNS_MALLOC 1
#endif
#endif

namespace {
// Plain thread_local scalars: constant-initialised in the static TLS block, so reading them
// from inside malloc allocates nothing and recurses into nothing.
thread_local bool t_counting = false;
thread_local long t_calls = 0;
std::atomic<std::size_t> g_bytes{0};

inline void count_call() {
  if (t_counting) ++t_calls;
}
inline void count_allocation(std::size_t bytes) {
  g_bytes.fetch_add(bytes, std::memory_order_relaxed);
  count_call();
}

long test_mallocs_per_window() {
  static const long n = [] {
    const char* v = std::getenv("FFRIG_TEST_MALLOC_IN_LOOP");
    return v != nullptr ? std::strtol(v, nullptr, 10) : 0L;
  }();
  return n;
}
}  // namespace

#ifdef FFRIG_SANITIZER_OWNS_MALLOC
// The sanitizer's runtime defines malloc itself (a definition here would hand it blocks it did
// not allocate); it calls these hooks on every allocation and free instead.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t size) { count_allocation(size); }
void on_free(const volatile void* p) {
  if (p != nullptr) count_call();
}
[[maybe_unused]] const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#else
// glibc's allocator under its exported names, for the replacements below to forward to.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
}

extern "C" {
void* malloc(std::size_t n) noexcept {
  count_allocation(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  count_allocation(n * size);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  count_allocation(n);
  return __libc_realloc(p, n);
}
void* reallocarray(void* p, std::size_t n, std::size_t size) noexcept {
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(n, size, &bytes)) {
    errno = ENOMEM;
    return nullptr;
  }
  return realloc(p, bytes);
}
void free(void* p) noexcept {
  if (p != nullptr) count_call();
  __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  count_allocation(n);
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  count_allocation(n);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  count_allocation(n);
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) noexcept {
  count_allocation(n);
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) noexcept {
  count_allocation(n);
  return __libc_pvalloc(n);
}
}
#endif

namespace ffrig::rig {

void begin_counting_allocations() {
  t_calls = 0;
  t_counting = true;
  // The test-only knob (alloc_counter.hpp): a C library's allocation, which a count of
  // operator new alone would miss. Through a volatile pointer, so the pair is not optimised out.
  void* (*volatile allocate)(std::size_t) = std::malloc;
  for (long i = 0; i < test_mallocs_per_window(); ++i) std::free(allocate(64));
}

long end_counting_allocations() {
  t_counting = false;
  return t_calls;
}

std::size_t heap_bytes_requested() { return g_bytes.load(std::memory_order_relaxed); }

bool counter_misses_aligned_allocations() {
#if defined(__SANITIZE_THREAD__)
  return true;
#elif defined(__has_feature)
  return __has_feature(thread_sanitizer);
#else
  return false;
#endif
}

}  // namespace ffrig::rig
