// Loss repair and resource limits (issue 13): the task assembler drops exact duplicates and
// refuses conflicting ones; repair requests are bounded before LCM's decoder allocates; the
// config refuses samples/tasks beyond their maxima, naming the file and key.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/repair.hpp"
#include "ffrig/rig/task_log.hpp"
#include "ffrig/session.hpp"

namespace ffrig::rig {
namespace {

constexpr int kN = 20;

ffrig_lcm::task_start_t start_of(const RigConfig& config) {
  std::vector<double> r(kN, 0.0);
  return make_task_start(config, "lockstep", 7, config.theta_init, r);
}

ffrig_lcm::servo_sample_t sample(std::int64_t k) {
  ffrig_lcm::servo_sample_t s{};
  s.utime = 1000 + k;
  s.task = 7;
  s.k = k;
  s.y = 1e-6 * static_cast<double>(k);
  s.e = -s.y;
  return s;
}

TEST(TaskAssembler, ExactDuplicateIsDroppedConflictIsRefused) {
  RigConfig config = paper_setup();
  config.samples = kN;
  TaskAssembler a("test");
  a.start(start_of(config));
  for (int k = 0; k < kN; ++k) EXPECT_EQ(a.sample(sample(k)), SampleFate::kNew);
  EXPECT_EQ(a.sample(sample(3)), SampleFate::kExactDuplicate);
  EXPECT_EQ(a.exact_duplicates(), 1);
  EXPECT_EQ(a.duplicates(), 0);
  EXPECT_EQ(a.samples_seen(), kN);

  ffrig_lcm::servo_sample_t other = sample(5);
  other.late = 1;  // one field differs: not a copy
  EXPECT_EQ(a.sample(other), SampleFate::kConflict);
  EXPECT_EQ(a.duplicates(), 1);
  ffrig_lcm::task_end_t end{};
  end.task = 7;
  end.usable = 1;
  a.end(end);
  try {
    a.take(config);
    FAIL() << "a conflicting duplicate must refuse the task";
  } catch (const TaskRefused& e) {
    EXPECT_NE(std::string(e.what()).find("1 duplicated with other content (k = 5)"),
              std::string::npos)
        << e.what();
  }
}

TEST(TaskAssembler, SamplesInAnyOrderAfterTheEndComplete) {
  RigConfig config = paper_setup();
  TaskAssembler a("test");
  a.start(start_of(config));
  for (int k = kN - 1; k >= 2; --k) a.sample(sample(k));
  ffrig_lcm::task_end_t end{};
  end.task = 7;
  a.end(end);
  ASSERT_EQ(a.missing().size(), 1u);
  EXPECT_EQ(a.missing()[0], (std::pair<long, long>{0, 1}));
  a.sample(sample(1));  // late, or repaired
  a.sample(sample(0));
  EXPECT_TRUE(a.missing().empty());
}

std::vector<std::uint8_t> encode(const ffrig_lcm::repair_request_t& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

TEST(RepairRequest, HoldsAtMostTheBoundAndRoundTrips) {
  std::vector<std::pair<long, long>> missing;
  for (long i = 0; i < 300; ++i) missing.emplace_back(10 * i, 10 * i + 2);
  const auto m = make_repair_request(4, missing, false);
  EXPECT_EQ(m.n_ranges, channel::kMaxRepairRanges);
  const auto bytes = encode(m);
  ffrig_lcm::repair_request_t back{};
  EXPECT_EQ(decode_repair_request(bytes.data(), bytes.size(), back), "");
  EXPECT_EQ(back.task, 4);
  EXPECT_EQ(back.first[127], 1270);
  EXPECT_EQ(back.last[127], 1272);
}

TEST(RepairRequest, HostileLengthsAreRefusedBeforeDecoding) {
  auto m = make_repair_request(4, {{1, 2}}, false);
  auto bytes = encode(m);
  // n_ranges sits after the 8-byte hash, utime, task and need_start: make it 2^31 - 1.
  const std::uint8_t huge[4] = {0x7f, 0xff, 0xff, 0xff};
  std::memcpy(bytes.data() + 25, huge, 4);
  ffrig_lcm::repair_request_t out{};
  EXPECT_NE(decode_repair_request(bytes.data(), bytes.size(), out).find("n_ranges = 2147483647"),
            std::string::npos);
  EXPECT_NE(decode_repair_request(bytes.data(), 10, out).find("too short"), std::string::npos);
  auto reversed = make_repair_request(4, {{9, 2}}, false);
  const auto rb = encode(reversed);
  EXPECT_NE(decode_repair_request(rb.data(), rb.size(), out).find("first 9 > last 2"),
            std::string::npos);
}

TEST(ResourceLimits, SamplesAndTasksBeyondTheirMaximaNameFileAndKey) {
  try {
    parse_rig_config("[rig]\nsamples = 1000000000\n", "big.toml");
    FAIL() << "1e9 samples must be refused";
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("big.toml:2"), std::string::npos) << w;
    EXPECT_NE(w.find("[rig] samples"), std::string::npos) << w;
    EXPECT_NE(w.find("max_samples = 10000000"), std::string::npos) << w;
  }
  EXPECT_THROW(parse_rig_config("[rig]\ntasks = 20\nmax_tasks = 10\n", "t.toml"), ConfigError);
  // Raising the maximum does not let a task exceed the machine's memory (1e12 x 32 bytes).
  EXPECT_THROW(
      parse_rig_config("[rig]\nsamples = 1000000000000\nmax_samples = 1000000000000\n", "m.toml"),
      ConfigError);
  EXPECT_EQ(parse_rig_config("[rig]\nsamples = 3000\nmax_samples = 3000\n", "ok.toml").samples,
            3000);
}

}  // namespace
}  // namespace ffrig::rig
