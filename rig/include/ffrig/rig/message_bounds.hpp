// Bounded decoding of the rig's messages. LCM's generated decode() resizes every array (and
// assigns every string) from its length field before it looks at the buffer, so a 94-byte
// theta_update_t claiming n_theta = 1e8 makes it allocate ~800 MB. Here each message's length
// fields are walked on the raw bytes first (LCM's encoding: an 8-byte type fingerprint, then the
// fields in order, big-endian; a string is an int32 length including its NUL, then the bytes),
// each checked against its configured maximum and against the bytes that are left; decode()
// runs only on a message that passed, so nothing is allocated from an oversized length.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace ffrig_lcm {
class heartbeat_t;
class plant_input_t;
class plant_output_t;
class servo_block_t;
class servo_sample_t;
class session_end_t;
class stage_output_t;
class task_end_t;
class task_file_t;
class task_start_t;
class theta_decision_t;
class theta_update_t;
class tuner_refusal_t;
}  // namespace ffrig_lcm

namespace ffrig::rig {

/// The largest length any field of a received message may claim ([lcm] max_*, documented in
/// config/paper.toml). A message over one is refused by name before anything is allocated.
struct MessageBounds {
  std::int64_t max_n_theta = 64;         ///< n_theta: parameters of theta
  std::int64_t max_basis_length = 4096;  ///< basis_length: FIR taps of a basis function
  std::int64_t max_samples = 1'000'000;  ///< samples: N of a task (the logger and tuner
                                         ///< allocate ~33 bytes per sample)
  std::int64_t max_string_bytes = 4096;  ///< any string, its NUL included
  std::int64_t max_warnings = 256;       ///< n_warnings of a theta_update_t
};

/// "" if the bytes are a message of type `Message` whose every length field is within `bounds`
/// and fits the bytes; else why not, e.g. "FFRIG_THETA: n_theta = 100000000 exceeds its maximum
/// 64 ([lcm] max_n_theta)". Allocates nothing but the returned text. Defined for every ffrig_lcm
/// type.
template <class Message>
std::string bounds_problem(const void* data, std::size_t size, const MessageBounds& bounds,
                           const char* channel);

/// The largest LCM encoding of a `Message` whose every length field is at its maximum in
/// `bounds` (fingerprint included, trailer not): what a receiver must be ready to take on a
/// channel of that type and no more (channel_bounds.hpp). Defined for every type below.
template <class Message>
std::size_t max_encoded_size(const MessageBounds& bounds);

#define FFRIG_BOUNDED_MESSAGE(T)                                                               \
  extern template std::string bounds_problem<ffrig_lcm::T>(const void*, std::size_t,           \
                                                           const MessageBounds&, const char*); \
  extern template std::size_t max_encoded_size<ffrig_lcm::T>(const MessageBounds&);
#undef FFRIG_BOUNDED_MESSAGE

/// Decodes `data` into `m` if bounds_problem() finds nothing and LCM's decode succeeds; else
/// leaves `why` saying what is wrong (the channel, the field, its value and maximum, or that it
/// does not decode as the type) and returns false. Never throws on bad bytes.
template <class Message>
bool decode_bounded(Message& m, const void* data, std::size_t size, const MessageBounds& bounds,
                    const char* channel, std::string& why) {
  why = bounds_problem<Message>(data, size, bounds, channel);
  if (!why.empty()) return false;
  try {
    if (m.decode(data, 0, static_cast<int>(size)) >= 0) return true;
  } catch (const std::exception&) {  // bad_alloc cannot come from a checked length; be safe
  }
  why = std::string("a message on ") + channel + " does not decode as " + Message::getTypeName();
  return false;
}

}  // namespace ffrig::rig
