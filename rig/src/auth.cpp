#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/clocks.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cctype>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>

#include "ffrig/enum_names.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/key_lookup.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {
namespace {

constexpr std::uint8_t kMagic[4] = {'F', 'F', 'R', 'A'};
constexpr std::uint8_t kVersion = 1;
constexpr char kDomain[] = "ffrig-auth-v1";
constexpr std::size_t kHeaderBytes = 32;  // the trailer before its tag
constexpr std::size_t kTagBytes = kTrailerBytes - kHeaderBytes;
static_assert(kTagBytes == crypto_generichash_BYTES, "a 32-byte BLAKE2b tag");
static_assert(kKeyBytes == crypto_generichash_KEYBYTES, "a 32-byte BLAKE2b key");

void init_sodium() {
  if (sodium_init() < 0) throw AuthError("libsodium cannot be initialised");
}

void put_u64(std::uint8_t* p, std::uint64_t v) {
  for (int i = 7; i >= 0; --i, v >>= 8) p[i] = static_cast<std::uint8_t>(v);
}
std::uint64_t get_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}

// The tag over domain, channel, payload and the trailer's header.
void compute_tag(const AuthKey& key, const char* channel, const std::uint8_t* payload,
                 std::size_t n, const std::uint8_t* header, std::uint8_t* tag) {
  crypto_generichash_state st;
  crypto_generichash_init(&st, key.data(), key.size(), kTagBytes);
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(kDomain), sizeof kDomain);
  const std::size_t clen = std::strlen(channel);
  std::uint8_t len[2] = {static_cast<std::uint8_t>(clen >> 8), static_cast<std::uint8_t>(clen)};
  crypto_generichash_update(&st, len, 2);
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(channel), clen);
  crypto_generichash_update(&st, payload, n);
  crypto_generichash_update(&st, header, kHeaderBytes);
  crypto_generichash_final(&st, tag, kTagBytes);
}

}  // namespace

// ---- key and session id -----------------------------------------------------------------------

AuthKey load_key_file(const std::string& path) {
  init_sodium();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0)
    throw AuthError(fmt::format("key file {}: cannot open: {}", path, std::strerror(errno)));
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw AuthError(fmt::format("key file {}: not a regular file", path));
  }
  if ((st.st_mode & 077) != 0) {
    ::close(fd);
    throw AuthError(fmt::format(
        "key file {}: mode {:04o} lets its group or others read or write it; only its owner may "
        "(chmod 600 {})",
        path, st.st_mode & 07777, path));
  }
  char text[130];
  const ssize_t got = ::read(fd, text, sizeof text);
  ::close(fd);
  if (got < 0)
    throw AuthError(fmt::format("key file {}: cannot read: {}", path, std::strerror(errno)));
  std::size_t n = static_cast<std::size_t>(got);
  while (n > 0 && std::isspace(static_cast<unsigned char>(text[n - 1]))) --n;
  AuthKey key{};
  std::size_t bin = 0;
  const char* end = nullptr;
  if (n != 2 * kKeyBytes ||
      sodium_hex2bin(key.data(), key.size(), text, n, nullptr, &bin, &end) != 0 || bin != kKeyBytes)
    throw AuthError(fmt::format(
        "key file {}: expected {} hex digits (a {}-byte key, e.g. from `scripts/rig up`)", path,
        2 * kKeyBytes, kKeyBytes));
  return key;
}

void create_key_file(const std::string& path) {
  init_sodium();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
  if (fd < 0)
    throw AuthError(fmt::format("key file {}: cannot create: {}", path, std::strerror(errno)));
  AuthKey key;
  randombytes_buf(key.data(), key.size());
  char hex[2 * kKeyBytes + 2];
  sodium_bin2hex(hex, sizeof hex, key.data(), key.size());
  hex[2 * kKeyBytes] = '\n';
  const bool ok = ::write(fd, hex, 2 * kKeyBytes + 1) == static_cast<ssize_t>(2 * kKeyBytes + 1);
  sodium_memzero(key.data(), key.size());
  if (::close(fd) != 0 || !ok)
    throw AuthError(fmt::format("key file {}: cannot write: {}", path, std::strerror(errno)));
}

std::uint64_t parse_session_id(const std::string& text) {
  if (text.empty()) return 0;
  std::uint64_t v = 0;
  if (text.size() > 16) throw AuthError("session id '" + text + "': at most 16 hex digits");
  for (char c : text) {
    if (!std::isxdigit(static_cast<unsigned char>(c)))
      throw AuthError("session id '" + text + "': expected hex digits");
    v = (v << 4) | static_cast<std::uint64_t>(std::isdigit(static_cast<unsigned char>(c))
                                                  ? c - '0'
                                                  : std::tolower(c) - 'a' + 10);
  }
  return v;
}

std::string session_id_text(std::uint64_t id) { return fmt::format("{:016x}", id); }

AuthSettings auth_settings(const LcmSettings& lcm, const AuthOptions& cli,
                           const std::string& config, const std::vector<std::string>& read_files) {
  AuthSettings a;
  a.session = parse_session_id(cli.session_id.empty() ? lcm.session_id : cli.session_id);
  if (cli.insecure) {  // overrides [lcm] key_file: the command line is explicit
    if (!cli.key_file.empty())
      throw AuthError("--insecure and --key-file " + cli.key_file + " contradict each other");
    return a;
  }
  const FoundKeyFile found = find_key_file(lcm, cli, config, read_files);  // @throws AuthError
  try {
    a.key = load_key_file(found.path);
  } catch (const AuthError& e) {
    // A key that is there but unusable is never replaced by the next place's: say where it was.
    if (found.where == "--key-file") throw;
    throw AuthError(fmt::format("{} (the bus key of {})", e.what(), found.where));
  }
  return a;
}

// ---- signing ----------------------------------------------------------------------------------

Signer::Signer(const AuthSettings& auth) : auth_(auth) {
  init_sodium();
  while (sender_ == 0) randombytes_buf(&sender_, sizeof sender_);
}

std::size_t Signer::seal(const char* channel, std::uint8_t* buf, std::size_t n,
                         std::size_t capacity) noexcept {
  if (!auth_.key || capacity < n + kTrailerBytes) return n;
  std::uint8_t* t = buf + n;
  std::memcpy(t, kMagic, 4);
  t[4] = kVersion;
  t[5] = t[6] = t[7] = 0;
  put_u64(t + 8, sender_);
  put_u64(t + 16, auth_.session);
  put_u64(t + 24, ++seq_);
  compute_tag(*auth_.key, channel, buf, n, t, t + kHeaderBytes);
  return n + kTrailerBytes;
}

int Signer::publish_encoded(lcm::LCM& lcm, const char* channel, std::uint8_t* buf, std::size_t n,
                            std::size_t capacity) noexcept {
  if (auth_.key && capacity < n + kTrailerBytes) {
    std::fprintf(stderr, "ffrig: no room for the authentication trailer on %s; not sent\n",
                 channel);
    return -1;
  }
  const std::size_t size = seal(channel, buf, n, capacity);
  return lcm_publish(lcm.getUnderlyingLCM(), channel, buf, static_cast<unsigned>(size));
}

// ---- verifying --------------------------------------------------------------------------------

namespace {
constexpr EnumName<AuthFailure> kAuthFailureTexts[] = {
    {AuthFailure::kOk, "authentic"},
    {AuthFailure::kTooLarge,
     "larger than any message of the channel under the configured bounds ([lcm] max_*)"},
    {AuthFailure::kNoTrailer,
     "no authentication trailer (an unsigned sender, or a rig without a key)"},
    {AuthFailure::kBadVersion, "unknown authentication trailer version"},
    {AuthFailure::kBadTag,
     "the authentication tag does not match (forged or altered, or another key)"},
    {AuthFailure::kOtherSession, "it belongs to another session"},
    {AuthFailure::kReplay,
     "replayed or reordered: its sequence number is not newer than the last one accepted from "
     "its sender"}};
}  // namespace

const char* auth_failure_text(AuthFailure f) { return name_in(kAuthFailureTexts, f); }

namespace {
// The trailer's fields, unverified: magic and version checked, `info` read, no tag computed.
AuthFailure read_trailer(const std::uint8_t* bytes, std::size_t size, std::size_t& payload,
                         TrailerInfo& info) noexcept {
  if (size < kTrailerBytes || std::memcmp(bytes + size - kTrailerBytes, kMagic, 4) != 0)
    return AuthFailure::kNoTrailer;
  const std::uint8_t* t = bytes + size - kTrailerBytes;
  if (t[4] != kVersion) return AuthFailure::kBadVersion;
  payload = size - kTrailerBytes;
  info.sender = get_u64(t + 8);
  info.session = get_u64(t + 16);
  info.seq = get_u64(t + 24);
  return AuthFailure::kOk;
}

// The tag over bytes[0, payload) and the trailer's header, compared with the trailer's.
bool tag_matches(const AuthKey& key, const char* channel, const std::uint8_t* bytes,
                 std::size_t payload) noexcept {
  const std::uint8_t* t = bytes + payload;
  std::uint8_t tag[kTagBytes];
  compute_tag(key, channel, bytes, payload, t, tag);
  return sodium_memcmp(tag, t + kHeaderBytes, kTagBytes) == 0;
}
}  // namespace

AuthFailure check_trailer(const AuthKey& key, const char* channel, const void* data,
                          std::size_t size, std::size_t& payload, TrailerInfo& info) noexcept {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  TrailerInfo claimed;
  const AuthFailure f = read_trailer(bytes, size, payload, claimed);
  if (f != AuthFailure::kOk) return f;
  if (!tag_matches(key, channel, bytes, payload)) return AuthFailure::kBadTag;
  info = claimed;
  return AuthFailure::kOk;
}

Verifier::Verifier(const AuthSettings& auth, const char* process, Heartbeat* heartbeat,
                   const MessageBounds& bounds)
    : auth_(auth), process_(process), heartbeat_(heartbeat), bounds_(channel_bounds(bounds)) {
  init_sodium();
}

std::size_t Verifier::max_bytes(const char* channel) noexcept {
  if (std::strcmp(bounds_[last_bound_].channel, channel) == 0)
    return bounds_[last_bound_].max_bytes;
  for (std::size_t i = 0; i < bounds_.size(); ++i)
    if (std::strcmp(bounds_[i].channel, channel) == 0) {
      last_bound_ = i;
      return bounds_[i].max_bytes;
    }
  return channel_max_bytes(bounds_, channel);  // not the rig's: the largest bound
}

AuthFailure Verifier::judge(const char* channel, const void* data, std::size_t size,
                            std::size_t& payload, TrailerInfo& info) noexcept {
  // What costs nothing first: the size and the claimed session. The tag is a hash over every
  // byte, so a forgery must not decide how many bytes are hashed.
  if (size > max_bytes(channel)) return AuthFailure::kTooLarge;
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  const AuthFailure f = read_trailer(bytes, size, payload, info);
  if (f != AuthFailure::kOk) return f;
  if (info.session != auth_.session) return AuthFailure::kOtherSession;
  if (!tag_matches(*auth_.key, channel, bytes, payload)) return AuthFailure::kBadTag;
  // The sender's entry; a new sender takes a free or the least recently used slot. Only
  // authentic messages get here, so a flood of forgeries cannot evict the rig's senders.
  Sender* slot = nullptr;
  Sender* oldest = &senders_[0];
  for (Sender& s : senders_) {
    if (s.id == info.sender) {
      slot = &s;
      break;
    }
    if (s.last_used < oldest->last_used) oldest = &s;
  }
  if (slot && info.seq <= slot->last_seq) return AuthFailure::kReplay;
  if (!slot) {
    slot = oldest;
    slot->id = info.sender;
  }
  slot->last_seq = info.seq;
  slot->last_used = ++uses_;
  return AuthFailure::kOk;
}

long Verifier::accept(const char* channel, const void* data, std::size_t size) noexcept {
  std::size_t payload = 0;
  TrailerInfo info;
  if (!auth_.key) {
    if (size <= max_bytes(channel)) return static_cast<long>(size);
    refuse(channel, size, AuthFailure::kTooLarge, info);
    return -1;
  }
  const AuthFailure f = judge(channel, data, size, payload, info);
  if (f == AuthFailure::kOk) return static_cast<long>(payload);
  refuse(channel, size, f, info);
  return -1;
}

void Verifier::refuse(const char* channel, std::size_t size, AuthFailure why,
                      const TrailerInfo& info) noexcept {
  ++refused_;
  if (why == AuthFailure::kTooLarge)
    std::snprintf(last_, sizeof last_, "on %s: %s (at most %zu bytes)", channel,
                  auth_failure_text(why), max_bytes(channel));
  else if (why == AuthFailure::kOtherSession)
    std::snprintf(last_, sizeof last_, "on %s: %s (%016" PRIx64 ", this is %016" PRIx64 ")",
                  channel, auth_failure_text(why), info.session, auth_.session);
  else if (why == AuthFailure::kReplay)
    std::snprintf(last_, sizeof last_, "on %s: %s (sender %016" PRIx64 ", sequence %" PRIu64 ")",
                  channel, auth_failure_text(why), info.sender, info.seq);
  else
    std::snprintf(last_, sizeof last_, "on %s: %s", channel, auth_failure_text(why));
  if (heartbeat_) heartbeat_->note_refusal(refused_, last_);
  const std::int64_t now = monotonic_ns();
  Said* said = nullptr;
  Said* oldest = &said_[0];
  for (Said& c : said_) {
    if (c.why == why && std::strncmp(c.channel, channel, sizeof c.channel) == 0) {
      said = &c;
      break;
    }
    if (c.ns < oldest->ns) oldest = &c;
  }
  if (said && now - said->ns < 1'000'000'000) {
    ++said->unsaid;
    return;
  }
  if (!said) {
    said = oldest;
    std::snprintf(said->channel, sizeof said->channel, "%s", channel);
    said->why = why;
    said->unsaid = 0;
  }
  said->ns = now;
  // The task the process is at (its heartbeat's): which task a forged message was aimed at.
  const std::int64_t task = heartbeat_ ? heartbeat_->task() : -1;
  char at[48] = "";
  if (task >= 0) std::snprintf(at, sizeof at, " at task %" PRId64, task);
  std::fprintf(stderr,
               "%s: refused a message of %zu bytes %s%s; dropped (%" PRId64 " refused in all",
               process_, size, last_, at, refused_);
  if (said->unsaid > 0)
    std::fprintf(stderr, "; %" PRId64 " more like it on %s not named: at most one line a second",
                 said->unsaid, channel);
  std::fprintf(stderr, ")\n");
  said->unsaid = 0;
}

long LogVerifier::check(const std::string& channel, const std::vector<std::uint8_t>& data,
                        std::string& why) {
  return check(channel, data.data(), data.size(), why);
}

long LogVerifier::check(const std::string& channel, const std::uint8_t* data, std::size_t size,
                        std::string& why) {
  std::size_t payload = 0;
  TrailerInfo info;
  // The expected session before the tag, as Verifier does: a foreign event costs no hash.
  AuthFailure f = read_trailer(data, size, payload, info);
  if (f == AuthFailure::kOk && (expected_ == 0 || info.session == expected_) &&
      !tag_matches(key_, channel.c_str(), data, payload))
    f = AuthFailure::kBadTag;
  if (f != AuthFailure::kOk) {
    why = auth_failure_text(f);
    return -1;
  }
  if (expected_ != 0 && info.session != expected_) {
    why = fmt::format("it belongs to session {}, not {}", session_id_text(info.session),
                      session_id_text(expected_));
    return -1;
  }
  if (!session_) session_ = info.session;
  if (info.session != *session_) {
    why = fmt::format("it belongs to session {}, earlier events to {}: the file mixes sessions",
                      session_id_text(info.session), session_id_text(*session_));
    return -1;
  }
  for (auto& [sender, seq] : last_seq_) {
    if (sender != info.sender) continue;
    if (info.seq <= seq) {
      why = fmt::format(
          "sequence number {} of sender {:016x} is not newer than {}: replayed or "
          "spliced",
          info.seq, info.sender, seq);
      return -1;
    }
    seq = info.seq;
    return static_cast<long>(payload);
  }
  last_seq_.emplace_back(info.sender, info.seq);
  return static_cast<long>(payload);
}

}  // namespace ffrig::rig
