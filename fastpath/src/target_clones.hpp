// Run-time dispatch of the hot loops (GCC ifunc): FFRIG_TARGET_CLONES compiles a function once
// per ISA and the loader picks the best the CPU has; -DFFRIG_NO_TARGET_CLONES builds the
// baseline only. The library is built with -ffp-contract=off, so the clones give the same bits.
// Trap: an AVX clone must not return with dirty upper registers (every helper it calls must be
// inlined, so that GCC ends it with vzeroupper); otherwise the SSE2 code after it (the closed
// loop) runs several times slower.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(FFRIG_NO_TARGET_CLONES)
#define FFRIG_TARGET_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define FFRIG_TARGET_CLONES
#endif

namespace ffrig {
// Whether 8 + 4 lanes of one loop fit the registers (the 32 of AVX-512, the clone the loader
// picks on such a CPU); only the speed depends on it.
inline bool avx512_lanes() {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(FFRIG_NO_TARGET_CLONES)
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  return avx512;
#else
  return false;
#endif
}
}  // namespace ffrig
