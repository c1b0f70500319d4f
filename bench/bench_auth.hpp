// The authentication settings the benches sign and verify with: a fixed key and session, so
// that every run hashes the same bytes.
#pragma once

#include "ffrig/rig/auth.hpp"

namespace ffrig::bench {

inline rig::AuthSettings bench_auth() {
  rig::AuthSettings a;
  rig::AuthKey k;
  k.fill(0x42);
  a.key = k;
  a.session = 0x5e55;
  return a;
}

}  // namespace ffrig::bench
