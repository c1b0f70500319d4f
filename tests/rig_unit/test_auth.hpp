// The tests' fixed bus key and session id: nodes, stand-ins and sealed task files sign and
// verify with it, so the tests run the authenticated path the rig runs by default.
#pragma once

#include <cstddef>
#include <cstdint>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig::test {

inline AuthSettings test_auth() {
  AuthSettings a;
  AuthKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(17 * i + 3);
  a.key = key;
  a.session = 0x5e55101d00000001ull;
  return a;
}

}  // namespace ffrig::rig::test
