// TunerNode --watch on memq://, with a stand-in logger announcing task files on FFRIG_TASK_FILE
// and an observer of FFRIG_THETA and FFRIG_TUNER_REFUSAL. A valid announcement gives the update
// the core library computes from the same file (bit for bit: the rig and the in-process engine
// give the same numbers); a file whose checksum, seal, task or place is wrong is refused naming
// what and where, and no theta is sent; an announcement that is not authentic is ignored.
#include "tuner_node.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <ffrig_lcm/task_file_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "../rig_unit/example_task.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/task_log.hpp"
#include "fnv1a_oracle.hpp"
#include "memq_bus.hpp"
#include "node_on_memq.hpp"
#include "sealed_task_file.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kTask = 3;

using ffrig::test::fnv1a64_of_file;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class TunerOnMemq : public test::NodeOnMemq {
 protected:
  TunerOnMemq() : NodeOnMemq("tuner") {
    config_.rig.samples = 2000;
    // m1 (z = Psi r, one solve): the example's made-up response (y = r delayed) is no closed
    // loop, so prop's bootstrap through (Cfb + Cff)^-1 would refuse it as unstable.
    config_.rig.estimator.method = Method::kMethod1;
    task_ = testing::example_task(config_.rig, kTask);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = fs::canonical(dir_).string() + "/task_0003.lcmlog";
    test::write_sealed_task_file(path_, task_, auth_);
    observer_.on<ffrig_lcm::theta_update_t>(channel::kTheta,
                                            [this](const auto& u) { thetas_.push_back(u); });
    observer_.on<ffrig_lcm::tuner_refusal_t>(channel::kTunerRefusal,
                                             [this](const auto& r) { refusals_.push_back(r); });
  }
  ~TunerOnMemq() override { fs::remove_all(dir_); }

  /// What a logger announces for the file at `path` (of task kTask, whole).
  ffrig_lcm::task_file_t announcement(const std::string& path) const {
    ffrig_lcm::task_file_t a{};
    a.task = kTask;
    a.path = path;
    a.index = dir_ + "/index.json";
    a.events = static_cast<std::int64_t>(task_.servo.size()) + 2;
    a.samples = a.servo_samples = static_cast<std::int64_t>(task_.servo.size());
    a.complete = 1;
    a.checksum = fnv1a64_of_file(path);
    return a;
  }
  /// The tuner with --watch --once; `announce` publishes once it is subscribed (memq:// drops a
  /// message no one subscribes to). Then what it sent reaches the observer. Returns run()'s exit
  /// code (0 update, 1 refusal).
  int run_tuner(const std::function<void()>& announce) {
    TunerNode node(config_, lcm_, heartbeat_, false, true, auth_, dir_);
    announce();
    const int code = node.run();
    handle_ready(lcm_);
    return code;
  }
  /// The single refusal; fails the test if there is not exactly one, or a theta was sent.
  ffrig_lcm::tuner_refusal_t the_refusal() const {
    EXPECT_TRUE(thetas_.empty()) << "a theta was sent for a refused file";
    EXPECT_EQ(refusals_.size(), 1u);
    return refusals_.empty() ? ffrig_lcm::tuner_refusal_t{} : refusals_[0];
  }

  test::StandIn logger_{lcm_, auth_, "logger stand-in"};
  test::StandIn observer_{lcm_, auth_, "observer"};
  testing::ExampleTask task_;
  // One folder per process: ctest runs the tests of this binary in parallel processes.
  std::string dir_ = ::testing::TempDir() + "ffrig-node-tuner-" + std::to_string(::getpid());
  std::string path_;
  std::vector<ffrig_lcm::theta_update_t> thetas_;
  std::vector<ffrig_lcm::tuner_refusal_t> refusals_;
};

TEST_F(TunerOnMemq, AValidTaskFileGivesTheUpdateTheCoreComputesFromIt) {
  EXPECT_EQ(run_tuner([&] { logger_.publish(channel::kTaskFile, announcement(path_)); }), 0);
  ASSERT_EQ(thetas_.size(), 1u);
  EXPECT_TRUE(refusals_.empty());
  const auto& m = thetas_[0];
  // The expectation: the core library's update on the file's data, outside the node.
  const TaskData data = read_task_file(path_, config_.rig, MessageBounds{}, &auth_);
  const Update expected = estimate_update(loop_model(config_.rig), config_.rig.estimator, data);
  EXPECT_EQ(m.task, kTask);
  EXPECT_EQ(m.second_task, -1);
  EXPECT_EQ(m.method, "m1");
  EXPECT_EQ(m.source, path_);
  EXPECT_EQ(m.n_theta, 2);
  EXPECT_EQ(m.theta_prev, task_.start.theta);  // the theta the task ran with
  ASSERT_EQ(m.theta_next.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(m.theta_next[static_cast<std::size_t>(i)], expected.theta_next[i]) << i;
    const auto u = static_cast<std::size_t>(i);
    EXPECT_EQ(m.delta[u], expected.delta[i]) << i;
    EXPECT_DOUBLE_EQ(m.theta_prev[u] + m.delta[u], m.theta_next[u])
        << i;  // theta^{j+1} = theta^j + delta
  }
  EXPECT_EQ(m.samples, 2000);
  EXPECT_EQ(logger_.refused() + observer_.refused(), 0);
}

TEST_F(TunerOnMemq, AChecksumThatDiffersIsRefusedNamingTheFile) {
  auto a = announcement(path_);
  a.checksum[0] = a.checksum[0] == '0' ? '1' : '0';
  EXPECT_EQ(run_tuner([&] { logger_.publish(channel::kTaskFile, a); }), 1);
  const auto r = the_refusal();
  EXPECT_EQ(r.task, kTask);
  EXPECT_EQ(r.source, path_);
  EXPECT_TRUE(contains(r.reason, path_ + ": its FNV-1a checksum differs")) << r.reason;
}

TEST_F(TunerOnMemq, AFileSealedWithAnotherKeyIsRefusedNamingTheEvent) {
  AuthSettings other = auth_;
  (*other.key)[5] ^= 0x40;
  test::write_sealed_task_file(path_, task_, other);
  // Announced with the checksum of the new bytes: only the seal is wrong.
  EXPECT_EQ(run_tuner([&] { logger_.publish(channel::kTaskFile, announcement(path_)); }), 1);
  const auto r = the_refusal();
  EXPECT_EQ(r.task, kTask);
  EXPECT_EQ(r.source, path_);
  EXPECT_TRUE(contains(r.reason, path_ + ": event 0 ")) << r.reason;
  EXPECT_TRUE(contains(r.reason, "fails authentication")) << r.reason;
}

TEST_F(TunerOnMemq, AFileOfAnotherTaskThanAnnouncedIsRefusedNamingBoth) {
  auto a = announcement(path_);
  a.task = kTask + 2;
  EXPECT_EQ(run_tuner([&] { logger_.publish(channel::kTaskFile, a); }), 1);
  const auto r = the_refusal();
  EXPECT_EQ(r.task, kTask + 2);
  EXPECT_EQ(r.source, path_);
  EXPECT_TRUE(contains(r.reason, path_ + ": it holds task 3, announced as task 5")) << r.reason;
}

TEST_F(TunerOnMemq, AFileTheLoggerFailedToWriteIsRefusedUnread) {
  auto a = announcement(path_);
  a.failed = 1;
  a.complete = 0;
  a.problem = "write failed: No space left on device";
  EXPECT_EQ(run_tuner([&] { logger_.publish(channel::kTaskFile, a); }), 1);
  const auto r = the_refusal();
  EXPECT_TRUE(contains(r.reason, path_ + ": the logger could not write it whole (write failed: "))
      << r.reason;
}

TEST_F(TunerOnMemq, AFileOutsideTheSessionFolderIsRefusedUnread) {
  const std::string outside = fs::canonical(dir_).parent_path().string() + "/ffrig-node-tuner-" +
                              std::to_string(::getpid()) + "-outside.lcmlog";
  fs::copy_file(path_, outside, fs::copy_options::overwrite_existing);
  const int code = run_tuner([&] { logger_.publish(channel::kTaskFile, announcement(outside)); });
  fs::remove(outside);
  EXPECT_EQ(code, 1);
  const auto r = the_refusal();
  EXPECT_EQ(r.source, outside);
  EXPECT_TRUE(contains(r.reason, outside + ": refused: ")) << r.reason;
}

TEST_F(TunerOnMemq, AnAnnouncementThatIsNotAuthenticIsIgnored) {
  // Signed with another key: the tuner does not read the file it names (a checksum that would
  // be refused, were it read); the authentic announcement after it is the one answered.
  AuthSettings other = auth_;
  (*other.key)[0] ^= 1;
  test::StandIn intruder(lcm_, other, "intruder");
  auto forged = announcement(path_);
  forged.checksum = "0000000000000000";
  EXPECT_EQ(run_tuner([&] {
              intruder.publish(channel::kTaskFile, forged);
              logger_.publish(channel::kTaskFile, announcement(path_));
            }),
            0);
  EXPECT_TRUE(refusals_.empty());
  ASSERT_EQ(thetas_.size(), 1u);
  EXPECT_EQ(thetas_[0].task, kTask);
  EXPECT_GE(heartbeat_.decode_errors(), 1);  // the forged one, counted as refused
}

}  // namespace
}  // namespace ffrig::rig
