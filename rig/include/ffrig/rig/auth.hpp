// Authenticated messages on the rig's bus. LCM has no security of its own: anyone on the
// multicast group can publish any channel. Every process therefore appends an authentication
// trailer to each message it publishes and drops, counts and names every message that does not
// verify. The .lcm types are unchanged: LCM's decoders stop at the end of a type's fields and
// ignore the trailer, so lcm-spy, lcm-logplayer and older tools still read every channel.
//
// Trailer (kTrailerBytes = 64, after the LCM encoding, integers big-endian like LCM's):
//   [0,4)   magic "FFRA"          [4]     version (1)        [5,8) zero
//   [8,16)  sender id: random per publishing instance (a process has one per LCM instance)
//   [16,24) session id: the same for every process of one session ([lcm] session_id)
//   [24,32) sequence number: 1, 2, ... per sender
//   [32,64) tag: keyed BLAKE2b-256 (libsodium crypto_generichash) with the rig's key over
//           domain "ffrig-auth-v1", the channel's length and name, the LCM payload and [0,32)
// A receiver accepts a message only if it is no larger than its channel can carry
// (channel_bounds.hpp), the tag verifies, the session id is its own and the
// sequence number is newer than the last one it accepted from that sender: forged, altered,
// foreign-session and replayed messages are all refused. The size and the session are checked
// before the tag: what a forgery claims never makes a receiver hash more than its channel's bound.
#pragma once

#include <lcm/lcm.h>
#include <lcm/lcm-cpp.hpp>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/errors.hpp"
#include "ffrig/rig/channel_bounds.hpp"

namespace ffrig::rig {

class Heartbeat;
struct LcmSettings;

/// The key is missing, unreadable, malformed or readable by others; the message names the file.
class AuthError : public Error {
 public:
  using Error::Error;
};

inline constexpr std::size_t kKeyBytes = 32;
inline constexpr std::size_t kTrailerBytes = 64;

using AuthKey = std::array<std::uint8_t, kKeyBytes>;

/// Reads a key file: 64 hex digits (optionally followed by a newline), a regular file that
/// neither its group nor others may read or write (mode 0600 or 0400).
/// @throws AuthError naming the file and what is wrong (e.g. "mode 0644: chmod 600 FILE").
AuthKey load_key_file(const std::string& path);
/// Creates a new random key file with mode 0600 (fails if it exists). @throws AuthError
void create_key_file(const std::string& path);
/// "0123abcd..." (16 hex digits) <-> id. "" is 0 (no session id). @throws AuthError
std::uint64_t parse_session_id(const std::string& text);
std::string session_id_text(std::uint64_t id);

/// How a process authenticates: a key (secure) or none (--insecure: the bus is trusted, nothing
/// is signed or checked), and the session id.
struct AuthSettings {
  std::optional<AuthKey> key;
  std::uint64_t session = 0;
  bool secure() const { return key.has_value(); }
};

/// The command line's say over authentication (--key-file, --session-id, --insecure).
struct AuthOptions {
  std::string key_file;
  std::string session_id;
  bool insecure = false;
};
/// The settings a process runs with: the key file found in the order of key_lookup.hpp
/// (--key-file, [lcm] key_file, the rig.toml beside each of `read_files`, $FFRIG_KEY_FILE,
/// ~/.config/ffrig/bus.key); --session-id else [lcm] session_id; --insecure: no key even if
/// [lcm] key_file names one. Without a key and without --insecure: @throws AuthError listing
/// every place looked in and why each had none (`config` names the file).
AuthSettings auth_settings(const LcmSettings& lcm, const AuthOptions& cli,
                           const std::string& config,
                           const std::vector<std::string>& read_files = {});

/// Signs what one instance publishes. Not thread-safe: one per publishing thread.
class Signer {
 public:
  explicit Signer(const AuthSettings& auth);

  /// Appends the trailer to the LCM encoding in buf[0, n) and returns the new size. `capacity`
  /// must be >= n + kTrailerBytes. Allocation-free (fit for the control loop). Insecure: n.
  std::size_t seal(const char* channel, std::uint8_t* buf, std::size_t n,
                   std::size_t capacity) noexcept;

  /// Seals buf[0, n) and publishes it on `channel` (LCM's C API: no std::string per message).
  /// Returns lcm_publish's status.
  int publish_encoded(lcm::LCM& lcm, const char* channel, std::uint8_t* buf, std::size_t n,
                      std::size_t capacity) noexcept;

  /// Encodes `msg`, seals and publishes it. The scratch buffer grows to the largest message
  /// ever sent and is then reused (no allocation for messages that fit).
  template <class Message>
  int publish(lcm::LCM& lcm, const char* channel, const Message& msg) {
    const int size = msg.getEncodedSize();
    if (size < 0) return -1;
    const std::size_t need = static_cast<std::size_t>(size) + kTrailerBytes;
    if (scratch_.size() < need) scratch_.resize(need);
    const int n = msg.encode(scratch_.data(), 0, size);
    if (n < 0) return -1;
    return publish_encoded(lcm, channel, scratch_.data(), static_cast<std::size_t>(n),
                           scratch_.size());
  }

  std::uint64_t sender() const { return sender_; }

 private:
  AuthSettings auth_;
  std::uint64_t sender_ = 0;
  std::uint64_t seq_ = 0;
  std::vector<std::uint8_t> scratch_;
};

/// Why a message was refused (kOk: accepted).
enum class AuthFailure { kOk, kTooLarge, kNoTrailer, kBadVersion, kBadTag, kOtherSession, kReplay };
const char* auth_failure_text(AuthFailure f);

/// The fields of a verified trailer.
struct TrailerInfo {
  std::uint64_t sender = 0, session = 0, seq = 0;
};

/// Checks the trailer of one message against `key` (tag only: no session or sequence rule).
/// On kOk, `payload` is the LCM encoding's size and `info` the trailer's fields.
AuthFailure check_trailer(const AuthKey& key, const char* channel, const void* data,
                          std::size_t size, std::size_t& payload, TrailerInfo& info) noexcept;

/// Checks what one process receives: its size against its channel's bound, its own session, the
/// tag, and that each sender's sequence numbers only grow (in that order: the first two cost
/// nothing, the tag is a hash over the whole message). Refused messages are counted (and in the
/// heartbeat's decode errors and last error) and named on stderr, at most one line per second and
/// channel (a flood on one channel does not hide a forgery on another). Allocation-free; not
/// thread-safe (use it from the thread that handles the LCM instance).
class Verifier {
 public:
  /// @param process "ffrig-controller" etc., for the stderr lines
  /// @param heartbeat counts the refusals there (nullptr: only here)
  /// @param bounds the process's [lcm] max_*: each channel's bound (channel_bounds.hpp)
  Verifier(const AuthSettings& auth, const char* process, Heartbeat* heartbeat,
           const MessageBounds& bounds = {});

  /// The payload size (the LCM encoding without the trailer) if the message is accepted, -1 if
  /// it is refused. Insecure: every message within its channel's bound, with its full size.
  long accept(const char* channel, const void* data, std::size_t size) noexcept;
  long accept(const lcm_recv_buf_t* rb, const char* channel) noexcept {
    return accept(channel, rb->data, rb->data_size);
  }
  /// Like accept; if accepted, `payload` is `rb` cut to the LCM encoding (true), else false.
  bool accept(const lcm_recv_buf_t* rb, const char* channel, lcm_recv_buf_t& payload) noexcept {
    const long n = accept(channel, rb->data, rb->data_size);
    if (n < 0) return false;
    payload = *rb;
    payload.data_size = static_cast<std::uint32_t>(n);
    return true;
  }
  long accept(const lcm::ReceiveBuffer* rb, const char* channel) noexcept {
    return accept(channel, rb->data, rb->data_size);
  }
  long accept(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
    return accept(channel.c_str(), rb->data, rb->data_size);
  }

  std::int64_t refused() const { return refused_; }
  /// The last refusal as "on CHANNEL: reason" ("" none).
  const char* last_refusal() const { return last_; }
  bool secure() const { return auth_.secure(); }

 private:
  AuthFailure judge(const char* channel, const void* data, std::size_t size, std::size_t& payload,
                    TrailerInfo& info) noexcept;
  void refuse(const char* channel, std::size_t size, AuthFailure why,
              const TrailerInfo& info) noexcept;
  /// The bound of `channel` (the last one asked for first: a process mostly hears one channel).
  std::size_t max_bytes(const char* channel) noexcept;

  struct Sender {
    std::uint64_t id = 0, last_seq = 0, last_used = 0;
  };
  static constexpr std::size_t kSenders = 64;  // a session has ~6 senders; LRU beyond

  AuthSettings auth_;
  const char* process_;
  Heartbeat* heartbeat_;
  ChannelBounds bounds_;
  std::size_t last_bound_ = 0;  // index into bounds_ of the last channel looked up
  std::array<Sender, kSenders> senders_{};
  std::uint64_t uses_ = 0;
  // Per channel and reason: when a refusal was last named, and how many since then were not (a
  // flood of one kind does not hide a refusal of another kind on the same channel).
  struct Said {
    char channel[64] = "";
    AuthFailure why = AuthFailure::kOk;
    std::int64_t ns = 0, unsaid = 0;
  };
  static constexpr std::size_t kChannels = 32;  // the rig has 14 channels; LRU beyond
  std::array<Said, kChannels> said_{};
  std::int64_t refused_ = 0;
  char last_[256] = "";
};

/// Checks the events of one logged file (ffrig-tuner --log / --watch): every event must carry a
/// valid tag, all of one session (`expected`, unless 0) and per sender in sequence order.
class LogVerifier {
 public:
  LogVerifier(const AuthKey& key, std::uint64_t expected_session)
      : key_(key), expected_(expected_session) {}
  /// The payload size, or -1 with `why` set to what is wrong (e.g. "the tag does not match").
  long check(const std::string& channel, const std::vector<std::uint8_t>& data, std::string& why);
  long check(const std::string& channel, const std::uint8_t* data, std::size_t size,
             std::string& why);

 private:
  AuthKey key_;
  std::uint64_t expected_;
  std::optional<std::uint64_t> session_;                           // of the first event
  std::vector<std::pair<std::uint64_t, std::uint64_t>> last_seq_;  // sender, seq
};

}  // namespace ffrig::rig
