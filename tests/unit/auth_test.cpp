// Authenticated messages (rig/auth.hpp): the trailer's layout against its documentation, what
// is accepted and refused (forged, altered, other channel, other key, other session, replayed),
// the key file's rules, and that LCM's decoder ignores the trailer.
#include "ffrig/rig/auth.hpp"

#include <gtest/gtest.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "../rig_unit/example_theta_update.hpp"

namespace ffrig::rig {
namespace {

AuthSettings settings(std::uint8_t fill, std::uint64_t session) {
  AuthSettings a;
  AuthKey k;
  k.fill(fill);
  a.key = k;
  a.session = session;
  return a;
}

std::vector<std::uint8_t> encoded_servo(std::int64_t k) {
  ffrig_lcm::servo_sample_t s{};
  s.task = 3;
  s.k = k;
  s.y = 1.25e-6;
  s.e = -2.5e-7;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(s.getEncodedSize()) + kTrailerBytes);
  buf.resize(static_cast<std::size_t>(s.encode(buf.data(), 0, static_cast<int>(buf.size()))));
  return buf;
}

// A sealed message as a receiver gets it.
std::vector<std::uint8_t> sealed(Signer& signer, const char* channel,
                                 std::vector<std::uint8_t> payload) {
  const std::size_t n = payload.size();
  payload.resize(n + kTrailerBytes);
  payload.resize(signer.seal(channel, payload.data(), n, payload.size()));
  return payload;
}

class AuthTest : public ::testing::Test {
 protected:
  AuthSettings auth_ = settings(7, 0x5e55);
  Signer signer_{auth_};
  Verifier verifier_{auth_, "auth_test", nullptr};
};

TEST_F(AuthTest, TrailerIsTheDocumentedLayoutAndTag) {
  const auto payload = encoded_servo(1);
  const auto m = sealed(signer_, "FFRIG_SERVO", payload);
  ASSERT_EQ(m.size(), payload.size() + 64);
  const std::uint8_t* t = m.data() + payload.size();
  EXPECT_EQ(std::memcmp(t, "FFRA", 4), 0);
  EXPECT_EQ(t[4], 1);
  std::uint64_t sender = 0, session = 0, seq = 0;
  for (int i = 0; i < 8; ++i) {
    sender = (sender << 8) | t[8 + i];
    session = (session << 8) | t[16 + i];
    seq = (seq << 8) | t[24 + i];
  }
  EXPECT_EQ(sender, signer_.sender());
  EXPECT_EQ(session, 0x5e55u);
  EXPECT_EQ(seq, 1u);
  // The tag recomputed here from the header comment's recipe, with libsodium directly.
  std::vector<std::uint8_t> input;
  const char domain[] = "ffrig-auth-v1";
  input.insert(input.end(), domain, domain + sizeof domain);  // with its NUL
  input.push_back(0);
  input.push_back(11);  // strlen("FFRIG_SERVO")
  const char ch[] = "FFRIG_SERVO";
  input.insert(input.end(), ch, ch + 11);
  input.insert(input.end(), payload.begin(), payload.end());
  input.insert(input.end(), t, t + 32);
  std::uint8_t tag[32];
  crypto_generichash(tag, 32, input.data(), input.size(), auth_.key->data(), 32);
  EXPECT_EQ(std::memcmp(tag, t + 32, 32), 0);
}

TEST_F(AuthTest, LcmDecodesASealedMessageAsTheBareOne) {
  const ffrig_lcm::theta_update_t m = test::theta_update(4, {22.0, 3e-5});
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()) + kTrailerBytes);
  const int n = m.encode(buf.data(), 0, m.getEncodedSize());
  const std::size_t total =
      signer_.seal("FFRIG_THETA", buf.data(), static_cast<std::size_t>(n), buf.size());
  ffrig_lcm::theta_update_t d{};
  ASSERT_EQ(d.decode(buf.data(), 0, static_cast<int>(total)), n);  // stops before the trailer
  EXPECT_EQ(d.theta_next, m.theta_next);
  EXPECT_EQ(verifier_.accept("FFRIG_THETA", buf.data(), total), n);
}

TEST_F(AuthTest, AcceptsEachGenuineMessageOnce) {
  const auto a = sealed(signer_, "FFRIG_SERVO", encoded_servo(1));
  const auto b = sealed(signer_, "FFRIG_SERVO", encoded_servo(2));
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", a.data(), a.size()),
            static_cast<long>(a.size() - kTrailerBytes));
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", a.data(), a.size()), -1);  // replayed
  EXPECT_GT(verifier_.accept("FFRIG_SERVO", b.data(), b.size()), 0);
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", a.data(), a.size()), -1);  // older than b
  EXPECT_EQ(verifier_.refused(), 2);
  EXPECT_NE(std::strstr(verifier_.last_refusal(), "replayed"), nullptr);
}

TEST_F(AuthTest, SendersAreSequencedIndependently) {
  Signer other(auth_);
  ASSERT_NE(other.sender(), signer_.sender());
  const auto a1 = sealed(signer_, "FFRIG_SERVO", encoded_servo(1));
  const auto a2 = sealed(signer_, "FFRIG_SERVO", encoded_servo(2));
  const auto b1 = sealed(other, "FFRIG_SERVO", encoded_servo(1));
  EXPECT_GT(verifier_.accept("FFRIG_SERVO", a1.data(), a1.size()), 0);
  EXPECT_GT(verifier_.accept("FFRIG_SERVO", a2.data(), a2.size()), 0);
  EXPECT_GT(verifier_.accept("FFRIG_SERVO", b1.data(), b1.size()), 0);  // seq 1, another sender
}

TEST_F(AuthTest, RefusesEveryAlteredOrForeignMessage) {
  auto m = sealed(signer_, "FFRIG_SERVO", encoded_servo(1));
  // Every single bit flipped, anywhere (payload or trailer), is refused.
  for (std::size_t i = 0; i < m.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto x = m;
      x[i] ^= static_cast<std::uint8_t>(1 << bit);
      EXPECT_EQ(verifier_.accept("FFRIG_SERVO", x.data(), x.size()), -1) << i << ":" << bit;
    }
  }
  // The genuine bytes on another channel: the channel is authenticated too.
  // (FFRIG_SERVO_BLK: a channel whose bound fits a servo sample; y's does not, issue 32)
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO_BLK", m.data(), m.size()), -1);
  EXPECT_NE(std::strstr(verifier_.last_refusal(), "does not match"), nullptr);
  // Another key.
  Signer stranger(settings(8, 0x5e55));
  const auto s = sealed(stranger, "FFRIG_SERVO", encoded_servo(1));
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", s.data(), s.size()), -1);
  // Another session, right key.
  Signer earlier(settings(7, 0x1234));
  const auto e = sealed(earlier, "FFRIG_SERVO", encoded_servo(1));
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", e.data(), e.size()), -1);
  EXPECT_NE(std::strstr(verifier_.last_refusal(), "another session"), nullptr);
  // No trailer at all, and a message shorter than one.
  const auto bare = encoded_servo(1);
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", bare.data(), bare.size()), -1);
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", bare.data(), 3), -1);
  // The genuine one still passes after all that.
  EXPECT_GT(verifier_.accept("FFRIG_SERVO", m.data(), m.size()), 0);
}

// Issue 32: what a forgery claims must not decide how much a receiver hashes. Larger than its
// channel's bound: refused on the size alone; another session: refused on the claimed session
// before the tag (a wrong tag would otherwise be the reason named).
TEST_F(AuthTest, ChecksSizeAndSessionBeforeTheTag) {
  const std::size_t bound = channel_max_bytes(channel_bounds(MessageBounds{}), "FFRIG_SERVO");
  std::vector<std::uint8_t> huge(bound + 1, 0);
  const std::size_t n = huge.size() - kTrailerBytes;
  huge.resize(signer_.seal("FFRIG_SERVO", huge.data(), n, huge.size()));
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", huge.data(), huge.size()), -1);  // genuine, too big
  EXPECT_NE(std::strstr(verifier_.last_refusal(), "larger than any message"), nullptr)
      << verifier_.last_refusal();
  EXPECT_NE(std::strstr(verifier_.last_refusal(),
                        ("at most " + std::to_string(bound) + " bytes").c_str()),
            nullptr);
  // At the bound exactly: accepted (the bound is what a genuine message may take).
  std::vector<std::uint8_t> full(bound, 0);
  full.resize(signer_.seal("FFRIG_SERVO", full.data(), bound - kTrailerBytes, full.size()));
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", full.data(), full.size()),
            static_cast<long>(bound - kTrailerBytes));
  // Another key and another session: the session is named, so no tag was computed first.
  Signer stranger(settings(8, 0x1234));
  const auto s = sealed(stranger, "FFRIG_SERVO", encoded_servo(1));
  EXPECT_EQ(verifier_.accept("FFRIG_SERVO", s.data(), s.size()), -1);
  EXPECT_NE(std::strstr(verifier_.last_refusal(), "another session"), nullptr)
      << verifier_.last_refusal();
  EXPECT_EQ(verifier_.refused(), 2);
}

TEST(AuthInsecure, RefusesOnlyWhatExceedsTheChannelsBound) {
  const AuthSettings none;
  Verifier verifier(none, "auth_test", nullptr);
  const std::size_t bound = channel_max_bytes(channel_bounds(MessageBounds{}), "FFRIG_PLANT_U");
  std::vector<std::uint8_t> m(bound + 1, 0);
  EXPECT_EQ(verifier.accept("FFRIG_PLANT_U", m.data(), bound), static_cast<long>(bound));
  EXPECT_EQ(verifier.accept("FFRIG_PLANT_U", m.data(), bound + 1), -1);
  EXPECT_EQ(verifier.refused(), 1);
}

TEST(AuthInsecure, SignsNothingAndAcceptsEverything) {
  const AuthSettings none;
  Signer signer(none);
  Verifier verifier(none, "auth_test", nullptr);
  auto m = encoded_servo(1);
  const std::size_t n = m.size();
  m.resize(n + kTrailerBytes);
  EXPECT_EQ(signer.seal("FFRIG_SERVO", m.data(), n, m.size()), n);
  EXPECT_EQ(verifier.accept("FFRIG_SERVO", m.data(), n), static_cast<long>(n));
}

std::string temp_path(const char* name) {
  return ::testing::TempDir() + "/ffrig_auth_" + std::to_string(getpid()) + "_" + name;
}

TEST(AuthKeyFile, CreatedOwnerOnlyAndLoaded) {
  const std::string path = temp_path("created.key");
  std::remove(path.c_str());
  create_key_file(path);
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const AuthKey a = load_key_file(path);
  EXPECT_NE(a, AuthKey{});
  EXPECT_THROW(create_key_file(path), AuthError);  // never overwritten
  std::remove(path.c_str());
}

TEST(AuthKeyFile, RefusesAReadableOrMalformedFile) {
  const std::string path = temp_path("readable.key");
  {
    std::ofstream f(path);
    f << std::string(64, 'a') << "\n";
  }
  chmod(path.c_str(), 0644);
  try {
    load_key_file(path);
    FAIL() << "a 0644 key was accepted";
  } catch (const AuthError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0644"), std::string::npos) << e.what();
  }
  chmod(path.c_str(), 0600);
  AuthKey expected;
  expected.fill(0xaa);
  EXPECT_EQ(load_key_file(path), expected);
  {
    std::ofstream f(path);
    f << std::string(63, 'a') << "\n";
  }
  EXPECT_THROW(load_key_file(path), AuthError);
  {
    std::ofstream f(path);
    f << std::string(63, 'a') << "g\n";
  }
  EXPECT_THROW(load_key_file(path), AuthError);
  std::remove(path.c_str());
  EXPECT_THROW(load_key_file(path), AuthError);  // missing
}

TEST(AuthSessionId, ParsesHex) {
  EXPECT_EQ(parse_session_id(""), 0u);
  EXPECT_EQ(parse_session_id("5e55101d00000001"), 0x5e55101d00000001u);
  EXPECT_EQ(session_id_text(0xabcu), "0000000000000abc");
  EXPECT_THROW(parse_session_id("12345678901234567"), AuthError);
  EXPECT_THROW(parse_session_id("xyz"), AuthError);
}

TEST(AuthLog, RefusesSplicedAndMixedFiles) {
  const AuthSettings s1 = settings(7, 1), s2 = settings(7, 2);
  Signer a(s1), b(s2);
  const auto m1 = sealed(a, "FFRIG_SERVO", encoded_servo(1));
  const auto m2 = sealed(a, "FFRIG_SERVO", encoded_servo(2));
  const auto other = sealed(b, "FFRIG_SERVO", encoded_servo(3));
  std::string why;
  {
    LogVerifier v(*s1.key, 0);  // any one session
    EXPECT_GT(v.check("FFRIG_SERVO", m1, why), 0);
    EXPECT_GT(v.check("FFRIG_SERVO", m2, why), 0);
    EXPECT_EQ(v.check("FFRIG_SERVO", other, why), -1);
    EXPECT_NE(why.find("mixes sessions"), std::string::npos) << why;
  }
  {
    LogVerifier v(*s1.key, 0);
    EXPECT_GT(v.check("FFRIG_SERVO", m2, why), 0);
    EXPECT_EQ(v.check("FFRIG_SERVO", m1, why), -1);  // out of order: spliced
  }
  {
    LogVerifier v(*s1.key, 2);  // the session the reader is in
    EXPECT_EQ(v.check("FFRIG_SERVO", m1, why), -1);
    EXPECT_GT(v.check("FFRIG_SERVO", other, why), 0);
  }
}

}  // namespace
}  // namespace ffrig::rig
