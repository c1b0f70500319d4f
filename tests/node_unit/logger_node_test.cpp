// LoggerNode on memq://, with a stand-in controller publishing one task (start, servo samples in
// blocks, end) and an observer of what the logger announces: a whole task becomes a task file that
// reads back with the samples sent and an announcement whose checksum is the file's; missing
// samples are asked for by range and, unrepaired, named with their ranges; a conflicting duplicate,
// a task start over its length bounds and an unsigned message are refused as the header of
// logger_node.cpp says. Expected values come from what the stand-in sent, not from the logger.
#include "logger_node.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <ffrig_lcm/repair_request_t.hpp>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

#include "../rig_unit/example_task.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/task_log.hpp"
#include "fnv1a_oracle.hpp"
#include "memq_bus.hpp"
#include "node_on_memq.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kTask = 3;
constexpr long kSamples = 2000;  // 1 s: the paper's reference needs 0.92 s

using ffrig::test::fnv1a64_of_file;

class LoggerOnMemq : public test::NodeOnMemq {
 protected:
  LoggerOnMemq() : NodeOnMemq("logger") {
    config_.rig.samples = kSamples;
    // Short repair timers: a test waits for the repair deadline in real time.
    config_.process = parse_process_settings(
        "[logger]\nrepair_timeout = 0.05\nrepair_interval = 0.01\n", config_.path);
    task_ = testing::example_task(config_.rig, kTask);
    observer_.on<ffrig_lcm::task_file_t>(channel::kTaskFile,
                                         [this](const auto& a) { announced_.push_back(a); });
    observer_.on<ffrig_lcm::repair_request_t>(channel::kRepairRequest,
                                              [this](const auto& r) { repairs_.push_back(r); });
    fs::remove_all(dir_);
  }
  ~LoggerOnMemq() override { fs::remove_all(dir_); }

  template <class Message>
  void send(const char* channel, const Message& m) {
    controller_.publish(channel, m);
    handle_ready(lcm_);
  }
  /// `samples` as the controller sends them: in blocks of up to 64, in order. Returns how many
  /// blocks went out.
  long send_servo(const std::vector<ffrig_lcm::servo_sample_t>& samples) {
    ffrig_lcm::servo_block_t b{};
    long blocks = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      b.samples[b.n++] = samples[i];
      if (b.n == ffrig_lcm::servo_block_t::CAPACITY || i + 1 == samples.size()) {
        b.task = kTask;
        servo_sender_.publish(channel::kServoBlock, b);
        handle_ready(lcm_);
        ++blocks;
        b = ffrig_lcm::servo_block_t{};
      }
    }
    return blocks;
  }
  std::vector<ffrig_lcm::servo_sample_t> samples(const std::vector<long>& ks) const {
    std::vector<ffrig_lcm::servo_sample_t> out;
    for (long k : ks) out.push_back(task_.servo[static_cast<std::size_t>(k)]);
    return out;
  }
  /// The task start, the servo samples whose k `skip` does not hold, and (if `end`) the end.
  /// Returns the blocks of servo samples sent.
  long send_task(const std::set<long>& skip = {}, bool end = true) {
    send(channel::kTaskStart, task_.start);
    std::vector<ffrig_lcm::servo_sample_t> kept;
    for (const auto& s : task_.servo)
      if (!skip.count(static_cast<long>(s.k))) kept.push_back(s);
    const long blocks = send_servo(kept);
    if (end) send(channel::kTaskEnd, task_.end);
    return blocks;
  }
  nlohmann::json index() const {
    std::ifstream in(dir_ + "/index.json");
    return nlohmann::json::parse(in);
  }
  std::string task_path() const { return fs::absolute(dir_ + "/task_0003.lcmlog").string(); }
  /// Waits out the repair deadline, then lets the logger's timer close the task.
  void after_repair_timeout(LoggerNode& node) {
    std::this_thread::sleep_for(
        std::chrono::duration<double>(config_.process.logger.repair_timeout + 0.02));
    node.tick();
    handle_ready(lcm_);
  }

  test::StandIn controller_{lcm_, auth_, "controller stand-in"};
  // The controller signs its servo blocks with a sender of their own (their own port).
  test::StandIn servo_sender_{lcm_, auth_, "controller stand-in, servo blocks"};
  test::StandIn observer_{lcm_, auth_, "observer"};
  testing::ExampleTask task_;
  // One folder per process: ctest runs the tests of this binary in parallel processes.
  std::string dir_ = ::testing::TempDir() + "ffrig-node-logger-" + std::to_string(::getpid());
  std::vector<ffrig_lcm::task_file_t> announced_;
  std::vector<ffrig_lcm::repair_request_t> repairs_;
};

TEST_F(LoggerOnMemq, AWholeTaskIsAFileThatReadsBackAndIsAnnouncedComplete) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  const long blocks = send_task();
  EXPECT_EQ(blocks, (kSamples + 63) / 64);
  ASSERT_EQ(announced_.size(), 1u);
  const auto& a = announced_[0];
  EXPECT_EQ(a.task, kTask);
  EXPECT_EQ(a.path, task_path());
  EXPECT_EQ(a.complete, 1);
  EXPECT_EQ(a.failed, 0);
  EXPECT_EQ(a.problem, "");
  EXPECT_EQ(a.samples, kSamples);
  EXPECT_EQ(a.servo_samples, kSamples);
  EXPECT_EQ(a.missing, 0);
  EXPECT_EQ(a.events, blocks + 2);  // start, the blocks of N samples, end
  EXPECT_EQ(a.checksum, fnv1a64_of_file(a.path));
  EXPECT_FALSE(fs::exists(a.path + ".part"));
  EXPECT_TRUE(repairs_.empty());
  // The file holds what was sent, sealed as it came (read with the key).
  const TaskData d = read_task_file(a.path, config_.rig, MessageBounds{}, &auth_);
  ASSERT_EQ(d.samples(), static_cast<std::size_t>(kSamples));
  EXPECT_EQ(d.task, kTask);
  for (std::size_t k : {0u, 1u, 500u, 999u}) {
    EXPECT_EQ(d.r[k], task_.servo[k].r) << k;
    EXPECT_EQ(d.e[k], task_.servo[k].e) << k;
  }
  const auto j = index();
  ASSERT_EQ(j["tasks"].size(), 1u);
  EXPECT_EQ(j["tasks"][0]["file"], "task_0003.lcmlog");
  EXPECT_EQ(j["tasks"][0]["complete"], true);
  EXPECT_EQ(j["tasks"][0]["servo_samples"], kSamples);
  EXPECT_EQ(j["tasks"][0]["checksum_fnv1a64"], a.checksum);
  EXPECT_EQ(node.tasks_in_index(), 1u);
  EXPECT_EQ(controller_.refused() + observer_.refused(), 0);
}

TEST_F(LoggerOnMemq, MissingSamplesAreAskedForByRangeThenNamedWithTheirRanges) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  send_task({10, 11, 12, 13, 14, kSamples - 1});
  // The end came with 6 samples missing: no announcement yet, a request for exactly those. (On a
  // slow machine a request for 10..14 alone may come mid-task, once repair_interval has passed:
  // the one that counts is the last, sent at the end.)
  EXPECT_TRUE(announced_.empty());
  ASSERT_GE(repairs_.size(), 1u);
  EXPECT_EQ(repairs_.back().task, kTask);
  EXPECT_EQ(repairs_.back().need_start, 0);
  EXPECT_EQ(repairs_.back().first, (std::vector<std::int64_t>{10, kSamples - 1}));
  EXPECT_EQ(repairs_.back().last, (std::vector<std::int64_t>{14, kSamples - 1}));
  after_repair_timeout(node);
  ASSERT_EQ(announced_.size(), 1u);
  const auto& a = announced_[0];
  EXPECT_EQ(a.complete, 0);
  EXPECT_EQ(a.missing, 6);
  EXPECT_EQ(a.servo_samples, kSamples - 6);
  EXPECT_NE(a.problem.find("samples still missing"), std::string::npos) << a.problem;
  EXPECT_EQ(a.checksum, fnv1a64_of_file(a.path));
  const auto t = index()["tasks"][0];
  EXPECT_EQ(t["complete"], false);
  EXPECT_EQ(t["missing"], 6);
  EXPECT_EQ(t["missing_ranges"], nlohmann::json::parse("[[10, 14], [1999, 1999]]"));
  EXPECT_EQ(t["problem"], a.problem);
  EXPECT_EQ(heartbeat_.lost(), 6);
  // The tuner refuses the file naming the same samples.
  try {
    read_task_file(a.path, config_.rig, MessageBounds{}, &auth_);
    ADD_FAILURE() << "a task file with samples missing was read as a task";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("10"), std::string::npos) << e.what();
  }
}

TEST_F(LoggerOnMemq, SamplesRepairedAfterTheEndMakeTheTaskWhole) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  send_task({10, 11, 12});
  ASSERT_GE(repairs_.size(), 1u);  // one mid-task too on a slow machine (above)
  EXPECT_TRUE(announced_.empty());
  send_servo(samples({10, 11, 12}));  // the controller's answer: one block
  ASSERT_EQ(announced_.size(), 1u);
  EXPECT_EQ(announced_[0].complete, 1);
  EXPECT_EQ(announced_[0].servo_samples, kSamples);
  EXPECT_EQ(index()["tasks"][0]["repaired"], 3);
  EXPECT_EQ(read_task_file(announced_[0].path, config_.rig, MessageBounds{}, &auth_).samples(),
            static_cast<std::size_t>(kSamples));
  // The end is the file's last event, after the repaired samples: the file replays in order.
  lcm::LogFile file(announced_[0].path, "r");
  std::string last;
  while (const lcm::LogEvent* e = file.readNextEvent()) last = e->channel;
  EXPECT_EQ(last, channel::kTaskEnd);
}

TEST_F(LoggerOnMemq, TheEndSentAgainWhileARepairRunsIsWrittenOnceLastAndTheTunerTakesTheFile) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  send_task({10, 11, 12});
  // The controller publishes its end again (end_resend_after) while the repair runs: newer
  // sequence numbers of the end's sender than the kept first end's.
  send(channel::kTaskEnd, task_.end);
  send(channel::kTaskEnd, task_.end);
  EXPECT_TRUE(announced_.empty());
  send_servo(samples({10, 11, 12}));
  ASSERT_EQ(announced_.size(), 1u);
  EXPECT_EQ(announced_[0].complete, 1) << announced_[0].problem;
  // The tuner's reader checks each sender's sequence numbers: before the fix it refused this
  // file ("sequence number ... is not newer than ...: replayed or spliced").
  EXPECT_EQ(read_task_file(announced_[0].path, config_.rig, MessageBounds{}, &auth_).samples(),
            static_cast<std::size_t>(kSamples));
  lcm::LogFile file(announced_[0].path, "r");
  std::vector<std::string> channels;
  while (const lcm::LogEvent* e = file.readNextEvent()) channels.push_back(e->channel);
  EXPECT_EQ(std::count(channels.begin(), channels.end(), channel::kTaskEnd), 1);
  EXPECT_EQ(channels.back(), channel::kTaskEnd);
  EXPECT_EQ(index()["tasks"][0]["tuner_accepts"], true);
  EXPECT_EQ(index()["tasks"][0]["usable"], true);
}

TEST_F(LoggerOnMemq, AFileTheTunersReaderRefusesIsNeitherCompleteNorUsableInTheIndex) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  // Every sample there, but the start announces another reference than the samples' r(k): the
  // logger's own count calls it whole, the tuner refuses it.
  task_.start.reference_fnv ^= 1;
  send_task();
  ASSERT_EQ(announced_.size(), 1u);
  EXPECT_EQ(announced_[0].complete, 0);
  EXPECT_NE(announced_[0].problem.find("the tuner's reader refuses it"), std::string::npos)
      << announced_[0].problem;
  EXPECT_NE(announced_[0].problem.find("differ from the reference the task start announced"),
            std::string::npos)
      << announced_[0].problem;
  const auto t = index()["tasks"][0];
  EXPECT_EQ(t["complete"], false);
  EXPECT_EQ(t["usable"], false);
  EXPECT_EQ(t["tuner_accepts"], false);
  EXPECT_EQ(t["problem"], announced_[0].problem);
}

TEST_F(LoggerOnMemq, AConflictingDuplicateIsNamedAndAnExactCopyDropped) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  send(channel::kTaskStart, task_.start);
  const long blocks = send_servo(task_.servo);
  send_servo(samples({7}));  // a network copy: dropped
  auto other = task_.servo[9];
  other.y += 1e-3;  // same (task, k), other content
  send_servo({other});
  send(channel::kTaskEnd, task_.end);
  ASSERT_EQ(announced_.size(), 1u);
  EXPECT_EQ(announced_[0].complete, 0);
  EXPECT_EQ(announced_[0].problem, "1 servo samples duplicated with other content");
  EXPECT_EQ(announced_[0].events, blocks + 3);  // the conflicting copy is kept as evidence
  const auto t = index()["tasks"][0];
  EXPECT_EQ(t["duplicates"], 1);
  EXPECT_EQ(t["exact_duplicates"], 1);
}

TEST_F(LoggerOnMemq, ABlockOfCopiesAndNewSamplesIsLoggedAndTheCopiesDropped) {
  // A repair that raced the original: some of the block's samples are held already.
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  const long blocks = send_task({20, 21});
  EXPECT_TRUE(announced_.empty());
  send_servo(samples({19, 20, 21, 22}));
  ASSERT_EQ(announced_.size(), 1u);
  EXPECT_EQ(announced_[0].complete, 1);
  const auto t = index()["tasks"][0];
  // Start, blocks, the repair block and the end: after the end only servo samples go into the
  // file (the logger's own repair requests are in session.lcmlog), the end last.
  EXPECT_GE(t["repair_requests"].get<long>(), 1);
  EXPECT_EQ(announced_[0].events, blocks + 3);
  EXPECT_EQ(t["repaired"], 2);
  EXPECT_EQ(t["exact_duplicates"], 2);
  EXPECT_EQ(read_task_file(announced_[0].path, config_.rig, MessageBounds{}, &auth_).samples(),
            static_cast<std::size_t>(kSamples));
}

TEST_F(LoggerOnMemq, BlocksBeforeTheirTaskStartAreKeptAndLoggedAfterIt) {
  // A logger slow to run handles its servo socket first: the task's first blocks before its start.
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  std::vector<ffrig_lcm::servo_sample_t> first(task_.servo.begin(), task_.servo.begin() + 128);
  std::vector<ffrig_lcm::servo_sample_t> rest(task_.servo.begin() + 128, task_.servo.end());
  const long early = send_servo(first);
  send(channel::kTaskStart, task_.start);
  const long blocks = early + send_servo(rest);
  send(channel::kTaskEnd, task_.end);
  ASSERT_EQ(announced_.size(), 1u);
  EXPECT_EQ(announced_[0].complete, 1);
  EXPECT_EQ(announced_[0].events, blocks + 2);
  EXPECT_TRUE(repairs_.empty());
  EXPECT_EQ(read_task_file(announced_[0].path, config_.rig, MessageBounds{}, &auth_).samples(),
            static_cast<std::size_t>(kSamples));
}

TEST_F(LoggerOnMemq, ABlockClaimingMoreThanItsCapacityIsNamedAndTheTaskIsIncomplete) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  send(channel::kTaskStart, task_.start);
  send_servo(task_.servo);
  ffrig_lcm::servo_block_t b{};
  b.task = kTask;
  b.n = ffrig_lcm::servo_block_t::CAPACITY;
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(b.getEncodedSize()));
  b.encode(buf.data(), 0, static_cast<int>(buf.size()));
  buf[8 + 8 + 8 + 3] = 65;  // n = 65: samples[64] is past the array
  controller_.publish_bytes(channel::kServoBlock, buf);
  handle_ready(lcm_);
  EXPECT_EQ(heartbeat_.decode_errors(), 1);
  send(channel::kTaskEnd, task_.end);
  ASSERT_EQ(announced_.size(), 1u);
  // Logged as it came: the reader names it and refuses the task.
  try {
    read_task_file(announced_[0].path, config_.rig, MessageBounds{}, &auth_);
    ADD_FAILURE() << "a task file with a block of n = 65 was read as a task";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("n = 65 outside 1..64"), std::string::npos) << e.what();
  }
}

TEST_F(LoggerOnMemq, ATaskStartOverItsLengthBoundsOpensNoFileAndTheEndAsksForTheStart) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  auto oversized = task_.start;
  // One byte more than [lcm] max_string_bytes allows (4096 with its NUL).
  oversized.reference =
      std::string(static_cast<std::size_t>(config_.process.lcm.bounds.max_string_bytes), 'x');
  send(channel::kTaskStart, oversized);
  EXPECT_EQ(heartbeat_.decode_errors(), 1);
  send_servo(task_.servo);  // no task open: not logged
  send(channel::kTaskEnd, task_.end);
  EXPECT_FALSE(fs::exists(task_path()));
  EXPECT_FALSE(fs::exists(task_path() + ".part"));
  EXPECT_TRUE(announced_.empty());
  ASSERT_EQ(repairs_.size(), 1u);
  EXPECT_EQ(repairs_[0].task, kTask);
  EXPECT_EQ(repairs_[0].need_start, 1);
  EXPECT_EQ(repairs_[0].first.size(), 0u);
  // The controller answers with the start and the samples again: the task is logged whole.
  send_task();
  ASSERT_EQ(announced_.size(), 1u);
  EXPECT_EQ(announced_[0].complete, 1);
  EXPECT_EQ(announced_[0].events, (kSamples + 63) / 64 + 2);
}

TEST_F(LoggerOnMemq, AnUnsignedTaskStartIsNotLogged) {
  LoggerNode node(config_, dir_, lcm_, heartbeat_, auth_);
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(task_.start.getEncodedSize()));
  task_.start.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm_.publish(channel::kTaskStart, buf.data(), static_cast<unsigned>(buf.size()));
  handle_ready(lcm_);
  send_servo(samples({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_FALSE(fs::exists(task_path() + ".part"));
  EXPECT_TRUE(announced_.empty());
  EXPECT_GE(heartbeat_.decode_errors(), 1);  // the refusal is counted with the decode errors
  EXPECT_EQ(node.tasks_in_index(), 0u);
}

}  // namespace
}  // namespace ffrig::rig
