#include "ffrig/rig/tag_lanes.hpp"

#include <sodium.h>

#include <algorithm>
#include <cstring>

namespace ffrig::rig {
namespace {

using u64 = std::uint64_t;
// One 64-bit word of each lane's message (GCC vector extension: AVX-512, AVX2 or SSE2 code).
typedef u64 Lanes __attribute__((vector_size(8 * TagLanes::kLanes)));

constexpr u64 kIv[8] = {0x6a09e667f3bcc908ull, 0xbb67ae8584caa73bull, 0x3c6ef372fe94f82bull,
                        0xa54ff53a5f1d36f1ull, 0x510e527fade682d1ull, 0x9b05688c2b3e6c1full,
                        0x1f83d9abfb41bd6bull, 0x5be0cd19137e2179ull};
constexpr std::uint8_t kSigma[12][16] = {{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15},
                                         {14, 10, 4, 8, 9, 15, 13, 6, 1, 12, 0, 2, 11, 7, 5, 3},
                                         {11, 8, 12, 0, 5, 2, 15, 13, 10, 14, 3, 6, 7, 1, 9, 4},
                                         {7, 9, 3, 1, 13, 12, 11, 14, 2, 6, 5, 10, 4, 0, 15, 8},
                                         {9, 0, 5, 7, 2, 4, 10, 15, 14, 1, 11, 12, 6, 8, 3, 13},
                                         {2, 12, 6, 10, 0, 11, 8, 3, 4, 13, 7, 5, 15, 14, 1, 9},
                                         {12, 5, 1, 15, 14, 13, 4, 10, 0, 7, 6, 3, 9, 2, 8, 11},
                                         {13, 11, 7, 14, 12, 1, 3, 9, 5, 0, 15, 4, 8, 6, 2, 10},
                                         {6, 15, 14, 9, 11, 3, 0, 8, 12, 2, 13, 7, 1, 4, 10, 5},
                                         {10, 2, 8, 4, 7, 6, 1, 5, 15, 11, 9, 14, 3, 12, 13, 0},
                                         {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15},
                                         {14, 10, 4, 8, 9, 15, 13, 6, 1, 12, 0, 2, 11, 7, 5, 3}};
constexpr std::size_t kBlock = 128;
constexpr char kDomain[] = "ffrig-auth-v1";  // as auth.cpp hashes it, with its NUL
constexpr std::size_t kHeaderBytes = 32;

// Inlined into each clone (an AVX clone that calls out returns with dirty upper registers).
#define FFRIG_INLINE inline __attribute__((always_inline))

template <int n, class V>
FFRIG_INLINE V rotr(V x) {
  return (x >> n) | (x << (64 - n));
}

// BLAKE2b's compression of one block `m` into `h`; `t`: the bytes hashed up to its end.
template <class V>
FFRIG_INLINE void compress(V* h, const V* m, u64 t, bool last) {
  V v[16] = {};
  for (int i = 0; i < 8; ++i) {
    v[i] = h[i];
    v[i + 8] = V{} + kIv[i];  // in every lane
  }
  v[12] ^= t;
  if (last) v[14] = ~v[14];
  auto g = [&](int a, int b, int c, int d, const V& x, const V& y) {
    v[a] = v[a] + v[b] + x;
    v[d] = rotr<32>(v[d] ^ v[a]);
    v[c] = v[c] + v[d];
    v[b] = rotr<24>(v[b] ^ v[c]);
    v[a] = v[a] + v[b] + y;
    v[d] = rotr<16>(v[d] ^ v[a]);
    v[c] = v[c] + v[d];
    v[b] = rotr<63>(v[b] ^ v[c]);
  };
  for (const auto& s : kSigma) {
    g(0, 4, 8, 12, m[s[0]], m[s[1]]);
    g(1, 5, 9, 13, m[s[2]], m[s[3]]);
    g(2, 6, 10, 14, m[s[4]], m[s[5]]);
    g(3, 7, 11, 15, m[s[6]], m[s[7]]);
    g(0, 5, 10, 15, m[s[8]], m[s[9]]);
    g(1, 6, 11, 12, m[s[10]], m[s[11]]);
    g(2, 7, 8, 13, m[s[12]], m[s[13]]);
    g(3, 4, 9, 14, m[s[14]], m[s[15]]);
  }
  for (int i = 0; i < 8; ++i) h[i] ^= v[i] ^ v[i + 8];
}

u64 load_le64(const std::uint8_t* p) {
  u64 v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

// The bytes one message hashes after the key's block, as consecutive pieces, copied out block
// by block (zeros past the end).
class Stream {
 public:
  Stream() = default;  // no bytes: an unused lane
  // In place: piece_[1] points into this object, so a Stream is never copied.
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  void assign(const TagLanes::Message& m) {
    const std::size_t clen = channel_length(m);
    length_[0] = static_cast<std::uint8_t>(clen >> 8);
    length_[1] = static_cast<std::uint8_t>(clen);
    piece_[0] = {reinterpret_cast<const std::uint8_t*>(kDomain), sizeof kDomain};
    piece_[1] = {length_, 2};
    piece_[2] = {reinterpret_cast<const std::uint8_t*>(m.channel), clen};
    piece_[3] = {m.payload, m.size};
    piece_[4] = {m.header, kHeaderBytes};
    at_ = 0;
    used_ = 0;
  }
  static std::size_t channel_length(const TagLanes::Message& m) {
    const void* nul = std::memchr(m.channel, 0, m.channel_size);
    return nul ? static_cast<std::size_t>(static_cast<const char*>(nul) - m.channel)
               : m.channel_size;
  }
  void next_block(std::uint8_t* out) {
    std::size_t filled = 0;
    while (filled < kBlock && at_ < 5) {
      const Piece& p = piece_[at_];
      const std::size_t n = std::min(kBlock - filled, p.size - used_);
      if (n > 0) std::memcpy(out + filled, p.data + used_, n);
      filled += n;
      used_ += n;
      if (used_ == p.size) {
        ++at_;
        used_ = 0;
      }
    }
    std::memset(out + filled, 0, kBlock - filled);
  }

 private:
  struct Piece {
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
  };
  std::uint8_t length_[2] = {0, 0};
  Piece piece_[5];
  int at_ = 0;  // the piece being copied
  std::size_t used_ = 0;
};

// The lanes' work, compiled once per ISA (GCC picks the best the CPU has at load time).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void lanes_tags(const u64* keyed, const TagLanes::Message* messages, std::size_t count,
                std::size_t bytes, AuthTag* tags) {
  constexpr std::size_t L = TagLanes::kLanes;
  Lanes h[8];
  for (int i = 0; i < 8; ++i)
    for (std::size_t l = 0; l < L; ++l) h[i][l] = keyed[i];
  Stream streams[L];  // unused lanes hash zeros; their result is not read
  for (std::size_t l = 0; l < count; ++l) streams[l].assign(messages[l]);
  const std::size_t blocks = (bytes + kBlock - 1) / kBlock;
  alignas(64) std::uint8_t block[kBlock];
  alignas(64) u64 words[16][L];  // word j of each lane's block
  Lanes m[16];
  for (std::size_t b = 0; b < blocks; ++b) {
    for (std::size_t l = 0; l < L; ++l) {
      streams[l].next_block(block);
      for (int j = 0; j < 16; ++j) words[j][l] = load_le64(block + 8 * j);
    }
    for (int j = 0; j < 16; ++j) std::memcpy(&m[j], words[j], sizeof m[j]);
    const bool last = b + 1 == blocks;
    compress(h, m, kBlock + (last ? bytes : (b + 1) * kBlock), last);
  }
  for (std::size_t l = 0; l < count; ++l)
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 8; ++k)
        tags[l][8 * i + k] = static_cast<std::uint8_t>(h[i][l] >> (8 * k));
}

}  // namespace

TagLanes::TagLanes(const AuthKey& key) {
  // The parameter block of a 32-byte tag with a 32-byte key, then the key's block (the key and
  // zeros), compressed as the first of more blocks: what every message's hash starts from.
  u64 h[8];
  for (int i = 0; i < 8; ++i) h[i] = kIv[i];
  h[0] ^= 0x01010000ull ^ (u64{kKeyBytes} << 8) ^ u64 { kAuthTagBytes };
  std::uint8_t block[kBlock] = {};
  std::memcpy(block, key.data(), key.size());
  u64 m[16];
  for (int j = 0; j < 16; ++j) m[j] = load_le64(block + 8 * j);
  compress(h, m, kBlock, false);
  std::copy(h, h + 8, keyed_.begin());
  sodium_memzero(block, sizeof block);
  sodium_memzero(m, sizeof m);
}

TagLanes::~TagLanes() { sodium_memzero(keyed_.data(), sizeof keyed_); }

std::size_t TagLanes::hashed_bytes(const Message& m) {
  return sizeof kDomain + 2 + Stream::channel_length(m) + m.size + kHeaderBytes;
}

void TagLanes::tags(const Message* messages, std::size_t count, AuthTag* tags) const noexcept {
  if (count == 0) return;
  lanes_tags(keyed_.data(), messages, std::min(count, kLanes), hashed_bytes(messages[0]), tags);
}

void check_trailers(const TagLanes& lanes, const SealedMessage* messages, std::size_t count,
                    TrailerVerdict* verdicts) noexcept {
  constexpr std::size_t L = TagLanes::kLanes;
  TagLanes::Message group[L];
  std::size_t index[L];  // the message of each lane
  AuthTag tags[L];
  std::size_t lanes_used = 0;
  std::size_t group_bytes = 0;
  auto flush = [&] {
    lanes.tags(group, lanes_used, tags);
    for (std::size_t l = 0; l < lanes_used; ++l) {
      TrailerVerdict& v = verdicts[index[l]];
      const std::uint8_t* trailer = group[l].header;
      if (sodium_memcmp(tags[l].data(), trailer + kHeaderBytes, kAuthTagBytes) != 0) {
        v.failure = AuthFailure::kBadTag;
      } else {
        v.failure = AuthFailure::kOk;
        v.info = trailer_info(trailer);
      }
    }
    lanes_used = 0;
  };
  for (std::size_t i = 0; i < count; ++i) {
    const SealedMessage& m = messages[i];
    TrailerVerdict& v = verdicts[i];
    v = TrailerVerdict{};
    v.failure = trailer_frame(m.data, m.size, v.payload);
    if (v.failure != AuthFailure::kOk) continue;
    const TagLanes::Message t{m.channel, m.channel_size, m.data, v.payload, m.data + v.payload};
    const std::size_t bytes = TagLanes::hashed_bytes(t);
    if (lanes_used > 0 && (bytes != group_bytes || lanes_used == L)) flush();
    group_bytes = bytes;
    index[lanes_used] = i;
    group[lanes_used++] = t;
  }
  if (lanes_used > 0) flush();
}

}  // namespace ffrig::rig
