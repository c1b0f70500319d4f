// Counts heap calls made by one thread while counting is on: linked into ffrig-controller (every
// task end reports the loop's heap calls: 0 in steady state is the contract, the integration
// tests check it) and into the unit test binaries that prove "no allocation".
//
// What is counted: every malloc, calloc, realloc, reallocarray, memalign, aligned_alloc,
// posix_memalign, valloc, pvalloc and free (of a non-null pointer) made by the counting thread,
// whoever makes it: operator new and delete (libstdc++ calls malloc and free), Eigen, liblcm,
// GLib and glibc itself. They are interposed in the process (the executable's definitions come
// first in symbol lookup; glibc supports replacing malloc so, and calls the replacement from
// within itself too) and forwarded to glibc's own allocator (__libc_malloc, ...). Under ASan or
// TSan the sanitizer owns malloc; there the sanitizer's malloc and free hooks count the same
// calls, except, under TSan, the aligned allocations (its hook is not called for them: clang 14's
// runtime). Not counted: memory the kernel maps without malloc (mmap, stacks of new threads).
#pragma once

#include <cstddef>

namespace ffrig::rig {

/// Starts counting this thread's heap calls from zero.
///
/// Test-only knob: when the environment variable FFRIG_TEST_MALLOC_IN_LOOP is a number N > 0,
/// every counting window starts with N malloc + free pairs made the way C libraries make them
/// (not through operator new), so that a test can show the count sees them (2 N calls).
void begin_counting_allocations();
/// Stops counting; returns this thread's heap calls since begin_counting_allocations().
long end_counting_allocations();
/// Bytes requested from the heap (malloc, calloc, realloc, aligned variants, operator new) by
/// every thread of this process since it started.
std::size_t heap_bytes_requested();
/// True where the count cannot see aligned allocations (posix_memalign, aligned_alloc): TSan.
bool counter_misses_aligned_allocations();

}  // namespace ffrig::rig
