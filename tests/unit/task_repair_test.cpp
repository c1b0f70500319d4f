// TaskRepair (controller/task_repair.hpp) on the memq:// bus with a stand-in logger: the samples
// a repair request names go out again from the kept task (clipped to what was closed), a request
// for another task is refused by name, and settling ends at the logger's announcement of the
// file, which reports the repairs; without a logger on the bus nothing is waited for.
#include "task_repair.hpp"

#include <gtest/gtest.h>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>

#include "controller_parts.hpp"
#include "ffrig/rig/repair.hpp"

namespace ffrig::rig {
namespace {

struct RepairRig : test::PartRig {
  explicit RepairRig(const LoadedConfig& config)
      : PartRig(config), logger(lcm, auth, "logger stand-in") {
    subscribe_c<PeerWatch, &PeerWatch::on_heartbeat>(
        lcm, std::string(channel::kHeartbeatPrefix) + ".*", &peers, 100);
    subscribe_c<TaskRepair, &TaskRepair::on_repair_request>(lcm, channel::kRepairRequest, &repair,
                                                            100);
    subscribe_c<TaskRepair, &TaskRepair::on_task_file>(lcm, channel::kTaskFile, &repair, 100);
    logger.on<ffrig_lcm::servo_block_t>(channel::kServoBlock, [this](const auto& b) {
      for (int i = 0; i < b.n; ++i) resent_k.push_back(b.samples[i].k);
      if (announce_after_repairs && b.task == 2) announce(2, true);
    });
    kept.end.task = 2;
    kept.end.samples_closed = 10;  // the task stopped after 10 samples
    for (std::size_t k = 0; k < kept.samples.size(); ++k) {
      kept.samples[k].task = 2;
      kept.samples[k].k = static_cast<std::int64_t>(k);
    }
  }
  void announce(std::int64_t task, bool complete) {
    ffrig_lcm::task_file_t f{};
    f.task = task;
    f.complete = complete ? 1 : 0;
    logger.publish(channel::kTaskFile, f);
  }
  test::StandIn logger;
  std::vector<std::int64_t> resent_k;
  bool announce_after_repairs = false;
};

const char* kShort = "wait_for = []\ntask_file_timeout = 5\nend_resend_after = 5\n";

TEST(TaskRepair, TheRequestedSamplesGoOutAgainUntilTheFileIsAnnounced) {
  RepairRig r(test::part_config(kShort));
  r.logger.publish_bytes("FFRIG_HEARTBEAT_LOGGER", {1});
  r.logger.publish(channel::kRepairRequest,
                   make_repair_request(2, {{3, 4}, {8, 40}}, false));  // 40: past the closed
  r.logger.publish(channel::kRepairRequest, make_repair_request(1, {{0, 0}}, false));
  handle_ready(r.lcm);
  r.announce_after_repairs = true;
  testing::internal::CaptureStderr();
  const auto settled = r.repair.settle_task_file(r.kept.end);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(r.resent_k, (std::vector<std::int64_t>{3, 4, 8, 9}));
  ASSERT_TRUE(settled.has_value());
  EXPECT_EQ(settled->repairs_sent, 4);
  EXPECT_TRUE(settled->complete);
  EXPECT_EQ(r.repair.repairs_sent(), 4);
  EXPECT_NE(err.find("repair request for task 1 ignored: only the samples of task 2 are kept"),
            std::string::npos)
      << err;
}

TEST(TaskRepair, WithoutALoggerNothingIsWaitedFor) {
  RepairRig r(test::part_config(kShort));
  EXPECT_EQ(r.peers.seen_ns(Peer::kLogger), 0);
  EXPECT_FALSE(r.repair.settle_task_file(r.kept.end).has_value());
  r.repair.resume_count(11);  // a resumed session counts on from its file
  EXPECT_EQ(r.repair.repairs_sent(), 11);
}

}  // namespace
}  // namespace ffrig::rig
