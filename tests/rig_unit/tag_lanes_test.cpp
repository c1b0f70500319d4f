// TagLanes (the tuner's tags of several messages at once) against the reference, libsodium's
// BLAKE2b through Signer::seal: the same tag for every payload length across the block
// boundaries, every lane count, channel names of several lengths and a name with a NUL inside.
#include "ffrig/rig/tag_lanes.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {
namespace {

struct Sealed {
  std::vector<std::uint8_t> bytes;  // payload and trailer
  std::size_t payload = 0;
};

Sealed seal(Signer& signer, const std::string& channel, std::size_t n, std::mt19937& rng) {
  Sealed s;
  s.payload = n;
  s.bytes.resize(n + kTrailerBytes);
  for (std::size_t i = 0; i < n; ++i) s.bytes[i] = static_cast<std::uint8_t>(rng());
  EXPECT_EQ(signer.seal(channel.c_str(), s.bytes.data(), n, s.bytes.size()), s.bytes.size());
  return s;
}

TagLanes::Message message(const std::string& channel_bytes, const Sealed& s) {
  return {channel_bytes.data(), channel_bytes.size(), s.bytes.data(), s.payload,
          s.bytes.data() + s.payload};
}

AuthSettings random_key(std::mt19937& rng) {
  AuthSettings a;
  AuthKey k;
  for (auto& b : k) b = static_cast<std::uint8_t>(rng());
  a.key = k;
  a.session = 0x5e55;
  return a;
}

TEST(TagLanesTest, EveryLengthAndLaneCountGivesLibsodiumsTag) {
  std::mt19937 rng(7);
  const AuthSettings auth = random_key(rng);
  Signer signer(auth);
  const TagLanes lanes(*auth.key);
  // The hashed bytes are 48 + channel + payload: lengths on both sides of 128, 256, 384.
  for (const std::string& channel :
       {std::string("FFRIG_SERVO"), std::string("X"), std::string(100, 'c')}) {
    for (std::size_t n = 0; n <= 420; ++n) {
      const std::size_t count = 1 + n % TagLanes::kLanes;
      std::vector<Sealed> sealed;
      std::vector<TagLanes::Message> messages;
      for (std::size_t l = 0; l < count; ++l) sealed.push_back(seal(signer, channel, n, rng));
      for (const Sealed& s : sealed) messages.push_back(message(channel, s));
      std::vector<AuthTag> tags(count);
      lanes.tags(messages.data(), count, tags.data());
      for (std::size_t l = 0; l < count; ++l) {
        const std::uint8_t* expected = sealed[l].bytes.data() + n + kTrailerBytes - kAuthTagBytes;
        EXPECT_EQ(std::memcmp(tags[l].data(), expected, kAuthTagBytes), 0)
            << channel.size() << "-byte channel, payload " << n << ", lane " << l << " of "
            << count;
      }
    }
  }
}

TEST(TagLanesTest, LanesOfOtherChannelsThatHashAsManyBytes) {
  // As in a task file: heartbeats of several processes side by side, each with its own name's
  // length (hashed as two bytes of each lane's own).
  std::mt19937 rng(5);
  const AuthSettings auth = random_key(rng);
  Signer signer(auth);
  const TagLanes lanes(*auth.key);
  std::vector<std::string> channels;
  std::vector<Sealed> sealed;
  for (std::size_t l = 0; l < TagLanes::kLanes; ++l) {
    channels.push_back(std::string(10 + 3 * l, static_cast<char>('A' + l)));
    sealed.push_back(seal(signer, channels.back(), 300 - 3 * l, rng));
  }
  std::vector<TagLanes::Message> messages;
  for (std::size_t l = 0; l < TagLanes::kLanes; ++l)
    messages.push_back(message(channels[l], sealed[l]));
  std::vector<AuthTag> tags(TagLanes::kLanes);
  lanes.tags(messages.data(), messages.size(), tags.data());
  for (std::size_t l = 0; l < TagLanes::kLanes; ++l) {
    const Sealed& s = sealed[l];
    EXPECT_EQ(std::memcmp(tags[l].data(), s.bytes.data() + s.payload + 32, kAuthTagBytes), 0)
        << "lane " << l;
  }
}

TEST(TagLanesTest, AChannelNameEndsAtItsFirstNulAsACString) {
  std::mt19937 rng(11);
  const AuthSettings auth = random_key(rng);
  Signer signer(auth);
  const TagLanes lanes(*auth.key);
  const Sealed s = seal(signer, "FFRIG_SERVO", 89, rng);
  const std::string with_nul("FFRIG_SERVO\0tail", 16);
  const TagLanes::Message m = message(with_nul, s);
  EXPECT_EQ(TagLanes::hashed_bytes(m), TagLanes::hashed_bytes(message("FFRIG_SERVO", s)));
  AuthTag tag;
  lanes.tags(&m, 1, &tag);
  EXPECT_EQ(std::memcmp(tag.data(), s.bytes.data() + 89 + 32, kAuthTagBytes), 0);
}

TEST(TagLanesTest, AnotherKeyGivesAnotherTag) {
  std::mt19937 rng(13);
  const AuthSettings auth = random_key(rng);
  Signer signer(auth);
  const Sealed s = seal(signer, "FFRIG_SERVO", 89, rng);
  AuthKey other = *auth.key;
  other[31] ^= 1;
  AuthTag tag;
  const TagLanes::Message m = message("FFRIG_SERVO", s);
  TagLanes(other).tags(&m, 1, &tag);
  EXPECT_NE(std::memcmp(tag.data(), s.bytes.data() + 89 + 32, kAuthTagBytes), 0);
}

}  // namespace
}  // namespace ffrig::rig
