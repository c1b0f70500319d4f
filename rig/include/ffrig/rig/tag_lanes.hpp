// The authentication tags of auth.hpp's trailer for several messages at once: the tuner checks
// one tag per event of a task file (6000 at N = 6000), which through libsodium's one message at
// a time cost about 0.7 us each, most of the path from task end to theta. Here BLAKE2b (RFC
// 7693) runs on kLanes messages side by side, one message per SIMD lane (the same instructions
// for each: messages of one call hash the same number of bytes), and the key's block, the same
// for every message, is compressed once at construction instead of once per message. The tags
// are bit for bit libsodium's crypto_generichash (auth.cpp's compute_tag, the reference):
// tests/rig_unit/tag_lanes_test.cpp compares them on every length and lane count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {

inline constexpr std::size_t kAuthTagBytes = 32;
using AuthTag = std::array<std::uint8_t, kAuthTagBytes>;

class TagLanes {
 public:
  static constexpr std::size_t kLanes = 8;

  /// One message as compute_tag hashes it: the channel's name (its bytes up to the first NUL,
  /// as a C string ends), the LCM payload and the trailer's 32-byte header.
  struct Message {
    const char* channel = nullptr;
    std::size_t channel_size = 0;
    const std::uint8_t* payload = nullptr;
    std::size_t size = 0;
    const std::uint8_t* header = nullptr;
  };

  explicit TagLanes(const AuthKey& key);
  ~TagLanes();  // the key's chaining value is zeroed
  TagLanes(const TagLanes&) = default;
  TagLanes& operator=(const TagLanes&) = default;

  /// The bytes BLAKE2b hashes for `m` after the key's block (domain, channel, payload, header).
  static std::size_t hashed_bytes(const Message& m);
  /// tags[i] = the tag of messages[i], for `count` (1..kLanes) messages of equal hashed_bytes.
  void tags(const Message* messages, std::size_t count, AuthTag* tags) const noexcept;

 private:
  std::array<std::uint64_t, 8> keyed_{};  // BLAKE2b's state after the key's block
};

/// One message with its trailer, as a receiver holds it (a task file's event).
struct SealedMessage {
  const char* channel = nullptr;  ///< the name's bytes (it ends at the first NUL, if any)
  std::size_t channel_size = 0;
  const std::uint8_t* data = nullptr;  ///< the LCM encoding and the trailer
  std::size_t size = 0;
};
/// check_trailer's verdict on one message.
struct TrailerVerdict {
  AuthFailure failure = AuthFailure::kNoTrailer;
  std::size_t payload = 0;  ///< set unless kNoTrailer or kBadVersion
  TrailerInfo info;         ///< set on kOk
};
/// check_trailer of each of `count` messages with the key of `lanes`, the same verdicts; the
/// tags of consecutive messages that hash the same number of bytes computed side by side.
void check_trailers(const TagLanes& lanes, const SealedMessage* messages, std::size_t count,
                    TrailerVerdict* verdicts) noexcept;

}  // namespace ffrig::rig
