// Bounded decoding (issue 12): the oversized length fields are refused by name before
// anything is allocated, and every genuine message passes the walk that checks them.
#include "ffrig/rig/message_bounds.hpp"

#include <gtest/gtest.h>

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

#include <cstring>

#include <fmt/format.h>

#include "allocated_bytes.hpp"
#include "example_task.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {
namespace {

using testing::bytes_allocated_by;

template <class M>
std::vector<std::uint8_t> encode(const M& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  EXPECT_GE(m.encode(b.data(), 0, static_cast<int>(b.size())), 0);
  return b;
}

void put_be32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = (v >> (24 - 8 * i)) & 0xff;
}

// A theta update with no parameters: method "prop", source "x". Its n_theta sits after the
// fingerprint (8), utime, task, second_task (24), method (4 + 5) and source (4 + 2): offset 47.
ffrig_lcm::theta_update_t empty_update() {
  ffrig_lcm::theta_update_t m{};
  m.method = "prop";
  m.source = "x";
  return m;
}
constexpr std::size_t kUpdateNTheta = 47;

TEST(MessageBounds, HugeNThetaIsRefusedByNameWithoutAllocating) {
  std::vector<std::uint8_t> b = encode(empty_update());
  ASSERT_EQ(b.size(), 84u);                 // the hand count above: 47 + 4 + 8 + 8 + 8 + 4 + 1 + 4
  put_be32(b, kUpdateNTheta, 100'000'000);  // the case: 790 MB in the controller
  ffrig_lcm::theta_update_t m{};
  std::string why;
  bool ok = true;
  const std::size_t bytes = bytes_allocated_by(
      [&] { ok = decode_bounded(m, b.data(), b.size(), MessageBounds{}, "FFRIG_THETA", why); });
  EXPECT_FALSE(ok);
  EXPECT_EQ(why, "FFRIG_THETA: n_theta = 100000000 exceeds its maximum 64 ([lcm] max_n_theta)");
  EXPECT_LT(bytes, 1024u);
}

TEST(MessageBounds, LcmAloneAllocatesFromTheLengthField) {
  // The reason for the pre-check: LCM's decode sizes the arrays before it looks at the buffer.
  std::vector<std::uint8_t> b = encode(empty_update());
  put_be32(b, kUpdateNTheta, 1'000'000);
  ffrig_lcm::theta_update_t m{};
  const std::size_t bytes = bytes_allocated_by([&] {
    try {
      EXPECT_LT(m.decode(b.data(), 0, static_cast<int>(b.size())), 0);
    } catch (const std::exception&) {
    }
  });
  EXPECT_GE(bytes, 8'000'000u);
  // ... and the bounded decode of the same bytes, with a maximum that lets it through the
  // length check, still refuses it: the arrays do not fit the 84 bytes.
  MessageBounds wide;
  wide.max_n_theta = 2'000'000;
  std::string why;
  EXPECT_FALSE(decode_bounded(m, b.data(), b.size(), wide, "FFRIG_THETA", why));
  EXPECT_NE(why.find("theta_prev needs 8000000 bytes at offset 51, the message has 33 left"),
            std::string::npos)
      << why;
}

TEST(MessageBounds, TaskStartWithHugeSamplesIsRefused) {
  const RigConfig c = paper_setup();
  ffrig_lcm::task_start_t s = make_task_start(c, "lockstep", 3, c.theta_init, reference_signal(c));
  s.samples = 20'000'000;  // the case: the logger went to 652 MB
  const std::vector<std::uint8_t> b = encode(s);
  ffrig_lcm::task_start_t m{};
  std::string why;
  EXPECT_FALSE(decode_bounded(m, b.data(), b.size(), MessageBounds{}, "FFRIG_TASK_START", why));
  EXPECT_EQ(why,
            "FFRIG_TASK_START: samples = 20000000 exceeds its maximum 1000000 ([lcm] max_samples)");
  // The assembler refuses it too if given one decoded elsewhere, and sizes nothing by it.
  TaskAssembler a("test", 1'000'000);
  EXPECT_LT(bytes_allocated_by([&] { a.start(s); }), 4096u);
  EXPECT_FALSE(a.started());
  ASSERT_EQ(a.problems().size(), 1u);
  EXPECT_NE(a.problems()[0].find("samples = 20000000, more than [lcm] max_samples"),
            std::string::npos);
}

TEST(MessageBounds, LongStringsNegativeAndZeroLengthsAreRefused) {
  ffrig_lcm::tuner_refusal_t r{};
  r.source = "live";
  r.reason = std::string(5000, 'x');
  std::vector<std::uint8_t> b = encode(r);
  std::string why = bounds_problem<ffrig_lcm::tuner_refusal_t>(b.data(), b.size(), {}, "CH");
  EXPECT_EQ(why, "CH: reason = 5001 exceeds its maximum 4096 ([lcm] max_string_bytes)");
  r.reason = "short";
  b = encode(r);
  // source's length sits after the fingerprint, utime and task: offset 24.
  put_be32(b, 24, 0xffffffffu);
  EXPECT_EQ(bounds_problem<ffrig_lcm::tuner_refusal_t>(b.data(), b.size(), {}, "CH"),
            "CH: source = -1 is negative");
  put_be32(b, 24, 0);
  EXPECT_EQ(bounds_problem<ffrig_lcm::tuner_refusal_t>(b.data(), b.size(), {}, "CH"),
            "CH: source: string length 0 (at least 1: its NUL)");
}

TEST(MessageBounds, AnotherTypeIsRefusedByItsFingerprint) {
  const std::vector<std::uint8_t> b = encode(empty_update());
  std::string why = bounds_problem<ffrig_lcm::theta_decision_t>(b.data(), b.size(), {}, "CH");
  EXPECT_EQ(why,
            "a message on CH does not decode as theta_decision_t (its type fingerprint "
            "differs)");
}

// Every genuine message passes; every proper prefix of it is refused (by the walk or by LCM),
// without throwing. The walk then covers each type's fields up to its last byte.
template <class M>
void genuine_passes_prefixes_fail(const M& m) {
  const std::vector<std::uint8_t> b = encode(m);
  const char* type = M::getTypeName();
  EXPECT_EQ(bounds_problem<M>(b.data(), b.size(), {}, type), "") << type;
  EXPECT_NE(bounds_problem<M>(b.data(), b.size() - 1, {}, type), "") << type;
  for (std::size_t n = 0; n < b.size(); ++n) {
    M out;
    std::string why;
    EXPECT_FALSE(decode_bounded(out, b.data(), n, MessageBounds{}, type, why)) << type << " " << n;
  }
  M out;
  std::string why;
  EXPECT_TRUE(decode_bounded(out, b.data(), b.size(), MessageBounds{}, type, why)) << why;
}

TEST(MessageBounds, EveryGenuineMessagePasses) {
  const RigConfig c = paper_setup();
  const testing::ExampleTask t = testing::example_task(c, 2);
  genuine_passes_prefixes_fail(t.start);
  genuine_passes_prefixes_fail(t.servo[10]);
  ffrig_lcm::task_end_t end = t.end;
  end.reason = "stopped";
  genuine_passes_prefixes_fail(end);
  Update u;
  u.task = 2;
  u.second_task = -1;
  u.theta_prev = u.theta_next = u.delta = u.std = u.ci95_low = u.ci95_high = c.theta_init;
  u.covariance = Eigen::Matrix2d::Identity();
  u.warnings = {"one", "two"};
  genuine_passes_prefixes_fail(to_message(u, "live"));
  ffrig_lcm::theta_decision_t d{};
  d.reason = "ok";
  d.n_theta = 2;
  d.theta = {1.0, 2.0};
  genuine_passes_prefixes_fail(d);
  ffrig_lcm::session_end_t se{};
  se.reason = "plant silent";
  se.n_theta = 2;
  se.final_theta = {22.0, 3e-5};
  se.frozen = 1;
  genuine_passes_prefixes_fail(se);
  ffrig_lcm::task_file_t f{};
  f.path = "/a/task_0002.lcmlog";
  f.index = "/a/index.json";
  f.checksum = "0123456789abcdef";
  genuine_passes_prefixes_fail(f);
  ffrig_lcm::heartbeat_t h{};
  h.process = "ffrig-tuner";
  h.state = "watching";
  h.state_code = ffrig_lcm::heartbeat_t::READY;
  h.last_error = "";
  genuine_passes_prefixes_fail(h);
  ffrig_lcm::tuner_refusal_t r{};
  r.source = "live";
  r.reason = "why";
  genuine_passes_prefixes_fail(r);
  genuine_passes_prefixes_fail(ffrig_lcm::plant_input_t{});
  genuine_passes_prefixes_fail(ffrig_lcm::plant_output_t{});
  genuine_passes_prefixes_fail(ffrig_lcm::stage_output_t{});
  ffrig_lcm::servo_block_t block{};
  block.task = 2;
  for (std::size_t k = 0; k < 5; ++k) block.samples[block.n++] = t.servo[k];
  genuine_passes_prefixes_fail(block);
}

TEST(MessageBounds, AServoBlockHoldsOneToCapacitySamples) {
  // n is what a reader loops over in samples[]: outside 1..64 the block is refused by name.
  const testing::ExampleTask t = testing::example_task(paper_setup(), 0);
  ffrig_lcm::servo_block_t block{};
  block.n = ffrig_lcm::servo_block_t::CAPACITY;
  for (std::int32_t i = 0; i < block.n; ++i)
    block.samples[i] = t.servo[static_cast<std::size_t>(i)];
  std::vector<std::uint8_t> b = encode(block);
  EXPECT_EQ(bounds_problem<ffrig_lcm::servo_block_t>(b.data(), b.size(), {}, "CH"), "");
  constexpr std::size_t kN = 8 + 8 + 8;  // after the fingerprint, utime and task
  for (const std::uint32_t n : {0u, 65u, 0x80000000u}) {
    put_be32(b, kN, n);
    EXPECT_EQ(bounds_problem<ffrig_lcm::servo_block_t>(b.data(), b.size(), {}, "CH"),
              fmt::format("CH: n = {} outside 1..64", static_cast<std::int32_t>(n)));
  }
}

}  // namespace
}  // namespace ffrig::rig
