// Seeded, platform-independent random numbers. The normal deviates come from our own
// Marsaglia polar method over xoshiro256++, not from std::normal_distribution, whose algorithm
// differs between standard libraries: a config and a seed must fix a run everywhere.
#pragma once

#include <cmath>
#include <cstdint>

namespace ffrig {

/// SplitMix64 step; used to spread a seed over a generator's state and to derive sub-seeds.
inline std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The seed of one noise stream: a function of the session seed, the realization (Monte Carlo
/// run) and the task id only, so that any task of any realization can be re-run alone.
std::uint64_t stream_seed(std::uint64_t session_seed, std::uint64_t realization,
                          std::uint64_t task);

/// xoshiro256++ (Blackman and Vigna), 2^256 - 1 period.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed = 0) { reseed(seed); }
  void reseed(std::uint64_t seed) {
    for (auto& s : s_) s = splitmix64(seed);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform on [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

/// Standard normal deviates (zero mean, unit variance), allocation-free.
class GaussianSource {
 public:
  explicit GaussianSource(std::uint64_t seed = 0) : rng_(seed) {}
  void reseed(std::uint64_t seed) {
    rng_.reseed(seed);
    has_spare_ = false;
  }
  double next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * rng_.uniform() - 1.0;
      v = 2.0 * rng_.uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

 private:
  Xoshiro256 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace ffrig
