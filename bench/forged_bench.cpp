// What a forged message costs a receiver now (issue 32: bounded cost before trust), against the
// baseline of a genuine one. Two stages:
// - the kernel: a forged LCM fragment (fragment 0 of a message declaring 2^28 - 64 bytes) sent
//   to a loopback UDP socket that carries the rig's bound filter (bound_filter.hpp) and dropped
//   there, against a genuine plant_input_t datagram sent and received (loopback delivers in the
//   sender's own system call, so the sender's CPU time holds the filter's);
// - the Verifier: a message over its channel's bound refused before any hash, a forgery at its
//   channel's bound (the most a forgery can still make a receiver hash: a theta_update_t at every
//   [lcm] max_*), against a genuine servo sample verified.
// And the cost before the bound: the tag over the payload per byte, times the 2^28 - 64 bytes
// LCM 1.3.1 reassembled for the forgery. Medians of repetitions; the ratios are printed at the end.
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>

#include <array>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bench_auth.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bound_filter.hpp"
#include "ffrig/rig/channel_bounds.hpp"
#include "median_runs.hpp"

namespace {

using namespace ffrig::rig;
using ffrig::bench::bench_auth;
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint32_t kForgedTotal = (std::uint32_t{1} << 28) - 64;

void be32(Bytes& b, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

// A loopback receiver with the bound filter of the plant's port, and a sender to it.
struct Loopback {
  int rx = -1, tx = -1;
  sockaddr_in to{};
  Loopback() {
    rx = socket(AF_INET, SOCK_DGRAM, 0);
    tx = socket(AF_INET, SOCK_DGRAM, 0);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof to;
    bind(rx, reinterpret_cast<sockaddr*>(&to), sizeof to);
    getsockname(rx, reinterpret_cast<sockaddr*>(&to), &len);
    const ChannelBounds table = channel_bounds(MessageBounds{});
    std::vector<DatagramBound> port;
    for (const ChannelBound& b : table)
      if (b.port_offset == 1) port.push_back({b.channel, static_cast<std::uint32_t>(b.max_bytes)});
    if (!attach_bound_filter(rx, bound_filter_program(port)).empty()) std::abort();
  }
  ~Loopback() {
    close(rx);
    close(tx);
  }
  void send(const Bytes& d) const {
    sendto(tx, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
};

Bytes lc02(const char* channel, const Bytes& payload) {
  Bytes b;
  be32(b, 0x4c433032);
  be32(b, 1);
  b.insert(b.end(), channel, channel + std::strlen(channel) + 1);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

Bytes forged_fragment0(const char* channel) {
  Bytes b;
  be32(b, 0x4c433033);
  be32(b, 7);
  be32(b, kForgedTotal);
  be32(b, 0);
  b.insert(b.end(), {0, 0, 0, 2});  // fragment 0 of 2
  b.insert(b.end(), channel, channel + std::strlen(channel) + 1);
  b.resize(b.size() + 1024, 0xa5);
  return b;
}

Bytes genuine_u(Signer& signer) {
  ffrig_lcm::plant_input_t u{};
  u.task = 1;
  u.k = 42;
  u.u = 0.25;
  Bytes b(static_cast<std::size_t>(u.getEncodedSize()) + kTrailerBytes);
  const int n = u.encode(b.data(), 0, u.getEncodedSize());
  b.resize(signer.seal("FFRIG_PLANT_U", b.data(), static_cast<std::size_t>(n), b.size()));
  return b;
}

// Baseline of the kernel stage: a genuine u(k) datagram through the filter, sent and received.
void BM_GenuineDatagram(benchmark::State& state) {
  Loopback l;
  Signer signer(bench_auth());
  const Bytes d = lc02("FFRIG_PLANT_U", genuine_u(signer));
  std::array<std::uint8_t, 2048> buf{};
  for (auto _ : state) {
    l.send(d);
    if (recv(l.rx, buf.data(), buf.size(), 0) != static_cast<ssize_t>(d.size()))
      state.SkipWithError("the genuine datagram did not arrive");
  }
}
BENCHMARK(BM_GenuineDatagram);

// The forgery's fragment 0 (1 kB and the claim of 2^28 - 64 bytes), dropped by the filter.
void BM_ForgedFragmentDropped(benchmark::State& state) {
  Loopback l;
  const Bytes d = forged_fragment0("FFRIG_PLANT_U");
  for (auto _ : state) l.send(d);
  std::array<std::uint8_t, 2048> buf{};
  if (recv(l.rx, buf.data(), buf.size(), MSG_DONTWAIT) >= 0)
    state.SkipWithError("a forged fragment came through the filter");
}
BENCHMARK(BM_ForgedFragmentDropped);

// Baseline of the Verifier stage: a sealed servo sample accepted.
void BM_VerifyGenuine(benchmark::State& state) {
  ffrig_lcm::servo_sample_t s{};
  Signer signer(bench_auth());
  Verifier verifier(bench_auth(), "bench", nullptr);
  constexpr std::size_t kBatch = 4096;
  std::vector<std::array<std::uint8_t, 128 + kTrailerBytes>> msgs(kBatch);
  std::size_t size = 0;
  const auto seal_all = [&] {
    for (auto& m : msgs) {
      const int n = s.encode(m.data(), 0, 128);
      size = signer.seal("FFRIG_SERVO", m.data(), static_cast<std::size_t>(n), m.size());
    }
  };
  seal_all();
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == kBatch) {
      state.PauseTiming();
      seal_all();
      i = 0;
      state.ResumeTiming();
    }
    if (verifier.accept("FFRIG_SERVO", msgs[i++].data(), size) < 0) state.SkipWithError("refused");
  }
}
BENCHMARK(BM_VerifyGenuine);

// A reassembled forgery of 2^28 - 64 bytes handed to the Verifier (what a receiver without the
// filter would get): refused on its size, no byte read. The buffer is never touched (no RSS).
void BM_RefuseOversize(benchmark::State& state) {
  std::vector<std::uint8_t> huge;
  huge.reserve(kForgedTotal);  // untouched pages: virtual only
  Verifier verifier(bench_auth(), "bench", nullptr);
  // (its refusal is named on stderr at most once a second)
  for (auto _ : state)
    if (verifier.accept("FFRIG_THETA", huge.data(), kForgedTotal) >= 0)
      state.SkipWithError("accepted");
}
BENCHMARK(BM_RefuseOversize);

// A forgery at its channel's bound (theta_update_t, every [lcm] max_* at its default), the
// session right, the tag wrong: hashed in full, the most a forgery still costs.
void BM_RefuseForgedAtBound(benchmark::State& state) {
  const std::size_t n = channel_max_bytes(channel_bounds(MessageBounds{}), "FFRIG_THETA");
  Bytes forged(n, 0x5a);
  Signer signer(bench_auth());
  signer.seal("FFRIG_THETA", forged.data(), n - kTrailerBytes, n);
  forged[n - 1] ^= 1;  // the tag no longer matches
  Verifier verifier(bench_auth(), "bench", nullptr);
  for (auto _ : state)
    if (verifier.accept("FFRIG_THETA", forged.data(), n) >= 0) state.SkipWithError("accepted");
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * n));
  state.counters["bytes"] = static_cast<double>(n);
}
BENCHMARK(BM_RefuseForgedAtBound);

// Before the bound: the tag over the whole payload, per byte (16 MB here; the forgery had 256).
void BM_TagPerByteBefore(benchmark::State& state) {
  constexpr std::size_t kBytes = std::size_t{16} << 20;
  Bytes forged(kBytes, 0x5a);
  Signer signer(bench_auth());
  signer.seal("FFRIG_THETA", forged.data(), kBytes - kTrailerBytes, kBytes);
  std::size_t payload = 0;
  TrailerInfo info;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        check_trailer(*bench_auth().key, "FFRIG_THETA", forged.data(), kBytes, payload, info));
  state.counters["bytes"] = static_cast<double>(kBytes);
}
BENCHMARK(BM_TagPerByteBefore)->Iterations(4);

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, double> m = ffrig::bench::run_medians(argc, argv, 5);
  const auto has = [&](const char* k) { return m.count(k) != 0; };
  if (has("BM_GenuineDatagram") && has("BM_ForgedFragmentDropped") && has("BM_VerifyGenuine") &&
      has("BM_RefuseOversize") && has("BM_RefuseForgedAtBound") && has("BM_TagPerByteBefore")) {
    const double genuine_dgram = m.at("BM_GenuineDatagram"),
                 dropped = m.at("BM_ForgedFragmentDropped"), verify = m.at("BM_VerifyGenuine"),
                 oversize = m.at("BM_RefuseOversize"), at_bound = m.at("BM_RefuseForgedAtBound");
    const double per_byte_before = m.at("BM_TagPerByteBefore") / static_cast<double>(16 << 20);
    const double bound =
        static_cast<double>(channel_max_bytes(channel_bounds(MessageBounds{}), "FFRIG_THETA"));
    std::printf(
        "\nmedians (CPU time)\n"
        "kernel: forged fragment (claims %u bytes) dropped %.2f us = %.2fx a genuine u(k) datagram "
        "sent and received (%.2f us)\n"
        "verifier: oversize message refused unread %.0f ns = %.2fx verifying a genuine servo "
        "sample (%.0f ns)\n"
        "verifier: forgery at the theta channel's bound (%.0f bytes) hashed and refused %.0f us "
        "= %.0fx a genuine sample (%.2f ns per byte)\n"
        "before the bound: %.2f ns per byte hashed: the %u-byte forgery cost %.2f s of hashing "
        "(plus its 256 MB) = %.0fx a genuine sample\n",
        kForgedTotal, dropped / 1e3, dropped / genuine_dgram, genuine_dgram / 1e3, oversize,
        oversize / verify, verify, bound, at_bound / 1e3, at_bound / verify, at_bound / bound,
        per_byte_before, kForgedTotal, per_byte_before * kForgedTotal / 1e9,
        per_byte_before * kForgedTotal / verify);
  }
  benchmark::Shutdown();
  return 0;
}
