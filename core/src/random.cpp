#include "ffrig/random.hpp"

#include <cmath>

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

namespace detail {

const ZigguratTables& ziggurat_tables() {
  static const ZigguratTables t = [] {
    // Doornik (2005), "An improved ziggurat method to generate normal random samples": R is
    // where the tail starts, V the area of each block.
    constexpr double kR = 3.442619855899;
    constexpr double kV = 9.91256303526217e-3;
    constexpr int kC = ZigguratTables::kBlocks;
    ZigguratTables z{};
    double f = std::exp(-0.5 * kR * kR);
    z.x[0] = kV / f;  // the bottom block (rectangle plus tail) as a rectangle of area V
    z.x[1] = kR;
    z.x[kC] = 0.0;
    for (int i = 2; i < kC; ++i) {
      z.x[i] = std::sqrt(-2.0 * std::log(kV / z.x[i - 1] + f));
      f = std::exp(-0.5 * z.x[i] * z.x[i]);
    }
    for (int i = 0; i < kC; ++i) z.r[i] = z.x[i + 1] / z.x[i];
    return z;
  }();
  return t;
}

}  // namespace detail

void GaussianSource::fill(double* out, std::size_t n) {
  Xoshiro256 rng = rng_;  // local: slow() may use rng_, so it is handed back around the call
  const detail::ZigguratTables* zig = zig_;
  for (std::size_t k = 0; k < n; ++k)
    for (;;) {  // next()'s steps, line for line
      const std::uint64_t bits = rng.next();
      const unsigned i = static_cast<unsigned>(bits & 0x7f);
      const double u = 2.0 * (static_cast<double>(bits >> 11) * 0x1.0p-53) - 1.0;
      if (std::fabs(u) < zig->r[i]) {
        out[k] = u * zig->x[i];
        break;
      }
      rng_ = rng;
      const double x = slow(i, u);
      rng = rng_;
      if (x == x) {
        out[k] = x;
        break;
      }
    }
  rng_ = rng;
}

double GaussianSource::slow(unsigned i, double u) {
  const detail::ZigguratTables& z = *zig_;
  if (i == 0) {
    // The tail beyond R (Marsaglia 1964), uniforms on (0, 1] so that log() stays finite.
    constexpr double kR = 3.442619855899;
    double x, y;
    do {
      x = std::log(1.0 - rng_.uniform()) / kR;
      y = std::log(1.0 - rng_.uniform());
    } while (-2.0 * y < x * x);
    return u < 0.0 ? x - kR : kR - x;
  }
  // A wedge between blocks i and i + 1: accept under the density.
  const double x = u * z.x[i];
  const double f0 = std::exp(-0.5 * (z.x[i] * z.x[i] - x * x));
  const double f1 = std::exp(-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x));
  if (f1 + (f0 - f1) * rng_.uniform() < 1.0) return x;
  return std::nan("");
}

}  // namespace ffrig
