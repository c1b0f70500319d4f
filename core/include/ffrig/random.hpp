// Seeded, platform-independent random numbers. The normal deviates come from our own ziggurat
// over xoshiro256++, not from std::normal_distribution, whose algorithm differs between standard
// libraries: a config and a seed must fix a run everywhere.
#pragma once

#include <cmath>
#include <cstddef>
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

namespace detail {
/// Layers of the normal ziggurat (Marsaglia and Tsang 2000, in Doornik's 2005 ZIGNOR form with
/// 128 blocks): x[0..128] and the ratios r[i] = x[i+1] / x[i]; computed once, thread-safely.
struct ZigguratTables {
  static constexpr int kBlocks = 128;
  double x[kBlocks + 1];
  double r[kBlocks];
};
const ZigguratTables& ziggurat_tables();
}  // namespace detail

/// Standard normal deviates (zero mean, unit variance), allocation-free. Ziggurat method: one
/// 64-bit draw per deviate in ~99% of the calls (the top 53 bits give u, the low 7 bits the
/// block, so the two never share a bit); the wedges and the tail (|x| > 3.44) are sampled
/// exactly by rejection.
class GaussianSource {
 public:
  explicit GaussianSource(std::uint64_t seed = 0) : rng_(seed), zig_(&detail::ziggurat_tables()) {}
  void reseed(std::uint64_t seed) { rng_.reseed(seed); }
  /// next() n times into out: the same deviates, faster (the generator's state stays in
  /// registers instead of memory, which the out-of-line slow path otherwise forces).
  void fill(double* out, std::size_t n);
  double next() {
    for (;;) {
      const std::uint64_t bits = rng_.next();
      const unsigned i = static_cast<unsigned>(bits & 0x7f);
      const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;
      if (std::fabs(u) < zig_->r[i]) return u * zig_->x[i];
      const double x = slow(i, u);
      if (x == x) return x;  // NaN: rejected in a wedge, draw again
    }
  }

 private:
  // The bottom block's tail or a wedge; NaN when the point is rejected.
  double slow(unsigned i, double u);
  Xoshiro256 rng_;
  const detail::ZigguratTables* zig_;
};

}  // namespace ffrig
