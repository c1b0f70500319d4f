#include "ffrig/random.hpp"

namespace ffrig {

std::uint64_t stream_seed(std::uint64_t session_seed, std::uint64_t realization,
                          std::uint64_t task) {
  // Chain SplitMix64 over the three keys: distinct (realization, task) pairs give unrelated
  // streams, and the result does not depend on how many streams were drawn before.
  std::uint64_t x = session_seed;
  std::uint64_t h = splitmix64(x);
  x = h ^ (realization * 0xd1342543de82ef95ULL);
  h = splitmix64(x);
  x = h ^ (task * 0xaf251af3b0f025b5ULL);
  return splitmix64(x);
}

}  // namespace ffrig
