#include "ffrig/rig/message_bounds.hpp"

#include <fmt/format.h>

#include <limits>

#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/session_end_t.hpp>
#include <ffrig_lcm/stage_output_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

namespace ffrig::rig {
namespace {

// Walks a message's encoding field by field. The first problem is kept; every later call is a
// no-op, so a walk reads as the message's field list. A measuring walk (no bytes) reads every
// length field as its maximum and counts the bytes: the largest encoding the bounds allow.
class Walk {
 public:
  Walk(const void* data, std::size_t size, const MessageBounds& bounds, const char* channel)
      : p_(static_cast<const std::uint8_t*>(data)),
        size_(size),
        bounds_(bounds),
        channel_(channel) {}
  /// A walk that measures the largest encoding under `bounds`.
  static Walk measuring(const MessageBounds& bounds) {
    Walk w(nullptr, std::numeric_limits<std::size_t>::max(), bounds, "");
    w.measuring_ = true;
    return w;
  }

  void fingerprint(std::int64_t expected, const char* type) {
    if (measuring_) return skip(8, type);
    if (!need(8, "the type fingerprint")) return;
    if (static_cast<std::int64_t>(take(8)) != expected)
      problem_ = fmt::format("a message on {} does not decode as {} (its type fingerprint differs)",
                             channel_, type);
  }
  void skip(std::size_t bytes, const char* field) {
    if (need(bytes, field)) pos_ += bytes;
  }
  void i8(const char* f) { skip(1, f); }
  void i64(const char* f) { skip(8, f); }
  void f64(const char* f) { skip(8, f); }
  void i32(const char* f) { skip(4, f); }
  /// An int64 field that sizes what a reader allocates (samples): checked, not skipped blindly.
  void count64(const char* field, std::int64_t max, const char* key) {
    if (measuring_) return skip(8, field);
    if (!need(8, field)) return;
    check_count(field, static_cast<std::int64_t>(take(8)), max, key);
  }
  /// An int32 count with fixed limits (not a length LCM allocates from, but one a reader loops
  /// over): checked against [lo, hi].
  void count32_within(const char* field, std::int64_t lo, std::int64_t hi) {
    if (measuring_) return skip(4, field);
    if (!need(4, field)) return;
    const auto v = static_cast<std::int64_t>(static_cast<std::int32_t>(take(4)));
    if (v < lo || v > hi) fail(fmt::format("{} = {} outside {}..{}", field, v, lo, hi));
  }
  /// An int32 length field; returns it (0 after a problem; measuring: `max`).
  std::int64_t length32(const char* field, std::int64_t max, const char* key) {
    if (measuring_) {
      skip(4, field);
      return max;
    }
    if (!need(4, field)) return 0;
    const auto v = static_cast<std::int64_t>(static_cast<std::int32_t>(take(4)));
    return check_count(field, v, max, key) ? v : 0;
  }
  void doubles(const char* field, std::int64_t count) {
    if (ok() && count > 0 && need_elements(field, count, 8))
      pos_ += static_cast<std::size_t>(count) * 8;
  }
  void strings(const char* field, std::int64_t count) {
    for (std::int64_t i = 0; i < count && ok(); ++i) string(field);
  }
  void string(const char* field) {
    const std::int64_t len = length32(field, bounds_.max_string_bytes, "max_string_bytes");
    if (!ok()) return;
    // The length counts the NUL: 0 would make LCM assign (size_t)-1 bytes.
    if (len < 1) return fail(fmt::format("{}: string length {} (at least 1: its NUL)", field, len));
    skip(static_cast<std::size_t>(len), field);
  }
  bool ok() const { return problem_.empty(); }
  const std::string& problem() const { return problem_; }
  /// The bytes walked so far (a measuring walk: the largest encoding).
  std::size_t bytes() const { return pos_; }

 private:
  bool need(std::size_t bytes, const char* field) {
    if (measuring_) return true;  // bounded counts of at most 8-byte elements: no overflow
    if (!ok()) return false;
    if (size_ - pos_ < bytes) {
      fail(fmt::format("{} needs {} bytes at offset {}, the message has {} left", field, bytes,
                       pos_, size_ - pos_));
      return false;
    }
    return true;
  }
  bool need_elements(const char* field, std::int64_t count, std::size_t each) {
    // count <= a configured maximum and each <= 8: no overflow.
    return need(static_cast<std::size_t>(count) * each, field);
  }
  bool check_count(const char* field, std::int64_t v, std::int64_t max, const char* key) {
    if (v < 0) {
      fail(fmt::format("{} = {} is negative", field, v));
      return false;
    }
    if (v > max) {
      fail(fmt::format("{} = {} exceeds its maximum {} ([lcm] {})", field, v, max, key));
      return false;
    }
    return true;
  }
  std::uint64_t take(int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | p_[pos_++];
    return v;
  }
  void fail(const std::string& what) {
    if (ok()) problem_ = channel_ + ": " + what;
  }

  const std::uint8_t* p_;
  std::size_t size_;
  std::size_t pos_ = 0;
  const MessageBounds& bounds_;
  std::string channel_;
  std::string problem_;
  bool measuring_ = false;
};

template <class Message>
Walk begin(const void* data, std::size_t size, const MessageBounds& b, const char* channel) {
  Walk w(data, size, b, channel);
  w.fingerprint(Message::getHash(), Message::getTypeName());
  return w;
}

// Messages of fixed size: decode() checks the size and allocates nothing.
template <class Message>
void fixed_size(Walk& w) {
  w.skip(static_cast<std::size_t>(Message{}.getEncodedSize()) - 8, Message::getTypeName());
}

// Each type's fields after its fingerprint, in order: one list serves both the check of a
// received message (bounds_problem) and its largest size (max_encoded_size).

void fields(Walk& w, const MessageBounds&, const ffrig_lcm::plant_input_t*) {
  fixed_size<ffrig_lcm::plant_input_t>(w);
}
void fields(Walk& w, const MessageBounds&, const ffrig_lcm::plant_output_t*) {
  fixed_size<ffrig_lcm::plant_output_t>(w);
}
void fields(Walk& w, const MessageBounds&, const ffrig_lcm::stage_output_t*) {
  fixed_size<ffrig_lcm::stage_output_t>(w);
}
void fields(Walk& w, const MessageBounds&, const ffrig_lcm::servo_sample_t*) {
  fixed_size<ffrig_lcm::servo_sample_t>(w);
}

void fields(Walk& w, const MessageBounds&, const ffrig_lcm::servo_block_t*) {
  // Fixed size, and n within 1..CAPACITY: a reader takes samples[0..n-1] only.
  using Block = ffrig_lcm::servo_block_t;
  w.i64("utime");
  w.i64("task");
  w.count32_within("n", 1, Block::CAPACITY);
  w.skip(static_cast<std::size_t>(Block::CAPACITY *
                                  ffrig_lcm::servo_sample_t{}._getEncodedSizeNoHash()),
         "samples");
}

void fields(Walk& w, const MessageBounds&, const ffrig_lcm::heartbeat_t*) {
  w.i64("utime");
  w.string("process");
  w.i32("pid");
  w.i64("seq");
  w.string("state");
  w.i64("task");
  w.i64("received");
  w.i64("decode_errors");
  w.i64("lost");
  w.string("last_error");
  w.i8("state_code");
}

void fields(Walk& w, const MessageBounds& b, const ffrig_lcm::task_start_t*) {
  w.i64("utime");
  w.i64("task");
  w.count64("samples", b.max_samples, "max_samples");
  w.f64("Ts");
  w.string("clock_mode");
  w.string("method");
  w.i64("seed");
  const std::int64_t n = w.length32("n_theta", b.max_n_theta, "max_n_theta");
  w.strings("theta_names", n);
  w.doubles("theta", n);
  const std::int64_t taps = w.length32("basis_length", b.max_basis_length, "max_basis_length");
  for (std::int64_t i = 0; i < n; ++i) w.doubles("basis", taps);
  w.string("reference");
  w.i64("reference_fnv");
  w.i64("theta_latency_us");
}

void fields(Walk& w, const MessageBounds& b, const ffrig_lcm::session_end_t*) {
  w.i64("utime");
  w.i8("complete");
  w.string("reason");
  for (const char* f :
       {"tasks_planned", "tasks_run", "updates_applied", "updates_refused", "converged_after"})
    w.i64(f);
  w.doubles("final_theta", w.length32("n_theta", b.max_n_theta, "max_n_theta"));
  w.i8("frozen");
}

void fields(Walk& w, const MessageBounds& b, const ffrig_lcm::task_end_t*) {
  w.i64("utime");
  w.i64("task");
  w.doubles("theta", w.length32("n_theta", b.max_n_theta, "max_n_theta"));
  w.count64("samples", b.max_samples, "max_samples");
  w.i64("samples_sent");
  w.i64("samples_closed");
  w.i8("status");
  w.i8("usable");
  w.string("reason");
  for (const char* f : {"overruns", "resends", "stale_y", "loop_allocations"}) w.i64(f);
  for (const char* f :
       {"latency_p50_us", "latency_p99_us", "latency_max_us", "error_rms", "duration_s"})
    w.f64(f);
}

void fields(Walk& w, const MessageBounds& b, const ffrig_lcm::task_file_t*) {
  w.i64("utime");
  w.i64("task");
  w.string("path");
  w.string("index");
  w.i64("events");
  w.i64("servo_samples");
  w.count64("samples", b.max_samples, "max_samples");
  w.i64("missing");
  w.i8("complete");
  w.string("checksum");
  w.i8("failed");
  w.string("problem");
}

void fields(Walk& w, const MessageBounds& b, const ffrig_lcm::theta_decision_t*) {
  w.i64("utime");
  w.i64("task");
  w.i64("for_task");
  w.i8("accepted");
  w.string("reason");
  w.doubles("theta", w.length32("n_theta", b.max_n_theta, "max_n_theta"));
}

void fields(Walk& w, const MessageBounds& b, const ffrig_lcm::theta_update_t*) {
  w.i64("utime");
  w.i64("task");
  w.i64("second_task");
  w.string("method");
  w.string("source");
  const std::int64_t n = w.length32("n_theta", b.max_n_theta, "max_n_theta");
  for (const char* f : {"theta_prev", "theta_next", "delta"}) w.doubles(f, n);
  for (std::int64_t i = 0; i < n; ++i) w.doubles("covariance", n);
  for (const char* f : {"std", "ci95_low", "ci95_high"}) w.doubles(f, n);
  w.f64("condition_number");
  w.f64("residual_rms");
  w.count64("samples", b.max_samples, "max_samples");
  w.i32("bootstrap_steps");
  w.i8("bootstrap_converged");
  w.strings("warnings", w.length32("n_warnings", b.max_warnings, "max_warnings"));
}

void fields(Walk& w, const MessageBounds&, const ffrig_lcm::tuner_refusal_t*) {
  w.i64("utime");
  w.i64("task");
  w.string("source");
  w.string("reason");
}

}  // namespace

template <class Message>
std::string bounds_problem(const void* data, std::size_t size, const MessageBounds& bounds,
                           const char* channel) {
  Walk w = begin<Message>(data, size, bounds, channel);
  fields(w, bounds, static_cast<const Message*>(nullptr));
  return w.problem();
}

template <class Message>
std::size_t max_encoded_size(const MessageBounds& bounds) {
  Walk w = Walk::measuring(bounds);
  w.fingerprint(Message::getHash(), Message::getTypeName());
  fields(w, bounds, static_cast<const Message*>(nullptr));
  return w.bytes();
}

#define FFRIG_BOUNDED_MESSAGE(T)                                                        \
  template std::string bounds_problem<ffrig_lcm::T>(const void*, std::size_t,           \
                                                    const MessageBounds&, const char*); \
  template std::size_t max_encoded_size<ffrig_lcm::T>(const MessageBounds&);
FFRIG_BOUNDED_MESSAGE(heartbeat_t)
FFRIG_BOUNDED_MESSAGE(plant_input_t)
FFRIG_BOUNDED_MESSAGE(plant_output_t)
FFRIG_BOUNDED_MESSAGE(servo_block_t)
FFRIG_BOUNDED_MESSAGE(servo_sample_t)
FFRIG_BOUNDED_MESSAGE(session_end_t)
FFRIG_BOUNDED_MESSAGE(stage_output_t)
FFRIG_BOUNDED_MESSAGE(task_end_t)
FFRIG_BOUNDED_MESSAGE(task_file_t)
FFRIG_BOUNDED_MESSAGE(task_start_t)
FFRIG_BOUNDED_MESSAGE(theta_decision_t)
FFRIG_BOUNDED_MESSAGE(theta_update_t)
FFRIG_BOUNDED_MESSAGE(tuner_refusal_t)
#undef FFRIG_BOUNDED_MESSAGE

}  // namespace ffrig::rig
