// What authentication costs per message (rig/auth.hpp), against the baseline of what the loop
// does anyway: encoding a servo sample. At 2 kHz the controller's per-sample path signs u(k),
// verifies y(k) and signs the servo sample: that sum is printed against the 500 us period.
// Medians of repetitions, all run in this one invocation; the ratios are printed at the end.
#include <benchmark/benchmark.h>

#include <ffrig_lcm/servo_sample_t.hpp>

#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bench_auth.hpp"
#include "ffrig/rig/auth.hpp"
#include "median_runs.hpp"

namespace {

using namespace ffrig::rig;
using ffrig::bench::bench_auth;

ffrig_lcm::servo_sample_t servo() {
  ffrig_lcm::servo_sample_t s{};
  s.task = 3;
  s.k = 1234;
  s.r = 1e-3;
  s.u = 0.25;
  s.y = 1e-3;
  s.e = 1e-8;
  return s;
}

// Baseline: the LCM encoding of one servo sample into a preallocated buffer.
// The sample index changes every time, as in the loop, so that nothing is hoisted.
void BM_EncodeServo(benchmark::State& state) {
  auto s = servo();
  std::array<std::uint8_t, 128 + kTrailerBytes> buf{};
  for (auto _ : state) {
    ++s.k;
    benchmark::DoNotOptimize(&s);
    benchmark::DoNotOptimize(s.encode(buf.data(), 0, 128));
    benchmark::DoNotOptimize(buf.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeServo);

// Encoding plus the trailer (keyed BLAKE2b over channel, payload and header).
void BM_EncodeSealServo(benchmark::State& state) {
  auto s = servo();
  Signer signer(bench_auth());
  std::array<std::uint8_t, 128 + kTrailerBytes> buf{};
  for (auto _ : state) {
    ++s.k;
    benchmark::DoNotOptimize(&s);
    const int n = s.encode(buf.data(), 0, 128);
    benchmark::DoNotOptimize(
        signer.seal("FFRIG_SERVO", buf.data(), static_cast<std::size_t>(n), buf.size()));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeSealServo);

// A receiver's check of one sealed servo sample (tag, session, the sender's sequence).
void BM_VerifyServo(benchmark::State& state) {
  const auto s = servo();
  Signer signer(bench_auth());
  Verifier verifier(bench_auth(), "bench", nullptr);
  // Pre-sealed messages with growing sequence numbers, so that every check is an acceptance.
  constexpr std::size_t kBatch = 4096;
  std::vector<std::array<std::uint8_t, 128 + kTrailerBytes>> msgs(kBatch);
  std::size_t size = 0;
  for (auto& m : msgs) {
    const int n = s.encode(m.data(), 0, 128);
    size = signer.seal("FFRIG_SERVO", m.data(), static_cast<std::size_t>(n), m.size());
  }
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == kBatch) {  // re-seal outside the timing with newer sequence numbers
      state.PauseTiming();
      for (auto& m : msgs) signer.seal("FFRIG_SERVO", m.data(), size - kTrailerBytes, m.size());
      i = 0;
      state.ResumeTiming();
    }
    if (verifier.accept("FFRIG_SERVO", msgs[i++].data(), size) < 0) state.SkipWithError("refused");
  }
}
BENCHMARK(BM_VerifyServo);

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, double> m = ffrig::bench::run_medians(argc, argv, 9);
  if (m.count("BM_EncodeServo") && m.count("BM_EncodeSealServo") && m.count("BM_VerifyServo")) {
    const double enc = m.at("BM_EncodeServo"), seal = m.at("BM_EncodeSealServo"),
                 verify = m.at("BM_VerifyServo");
    // Sign u, verify y; the servo block's seal comes once per 64 samples (not counted here).
    const double per_sample = (seal - enc) + verify;
    std::printf(
        "\nmedians (CPU time): encode %.1f ns, encode+seal %.0f ns (%.1fx encode alone), verify "
        "%.0f ns "
        "(%.1fx encode alone)\n"
        "controller per sample at 2 kHz: seal u + verify y = %.2f us = %.2f %% of "
        "the 500 us period\n",
        enc, seal, seal / enc, verify, verify / enc, per_sample / 1000.0,
        per_sample / 500e3 * 100.0);
  }
  benchmark::Shutdown();
  return 0;
}
