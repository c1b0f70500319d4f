// PeerWatch (controller/peer_watch.hpp) on the memq:// bus: a heartbeat counts for the process
// its channel names (any case, nothing longer), an unsigned one for none, and the start-up wait
// ends at once without wait_for and names its failure when a process never comes.
#include "peer_watch.hpp"

#include <gtest/gtest.h>

#include "controller_parts.hpp"

namespace ffrig::rig {
namespace {

using test::PartPorts;

TEST(PeerWatch, AHeartbeatCountsForTheProcessItsChannelNames) {
  PartPorts p(test::part_config());
  PeerWatch peers(p.ports());
  subscribe_c<PeerWatch, &PeerWatch::on_heartbeat>(
      p.lcm, std::string(channel::kHeartbeatPrefix) + ".*", &peers, 100);
  test::StandIn logger(p.lcm, p.auth, "logger stand-in");
  logger.publish_bytes("FFRIG_HEARTBEAT_LOGGERX", {1, 2, 3});  // not the logger's channel
  p.lcm.publish("FFRIG_HEARTBEAT_PLANT", "unsigned", 8);       // refused by the verifier
  handle_ready(p.lcm);
  EXPECT_EQ(peers.seen_ns(Peer::kLogger), 0);
  EXPECT_EQ(peers.seen_ns(Peer::kPlant), 0);
  logger.publish_bytes("FFRIG_HEARTBEAT_LOGGER", {1, 2, 3});
  handle_ready(p.lcm);
  EXPECT_GT(peers.seen_ns(Peer::kLogger), 0);
  EXPECT_EQ(peers.seen_ns(Peer::kPlant), 0);
  EXPECT_EQ(peers.seen_ns(Peer::kTuner), 0);
}

TEST(PeerWatch, WaitingEndsAtOnceWithoutWaitForAndFailsForAProcessThatNeverComes) {
  PartPorts none(test::part_config());
  EXPECT_TRUE(PeerWatch(none.ports()).wait_for_processes());
  PartPorts tuner(test::part_config("wait_for = [\"tuner\"]\nstartup_timeout = 0.05\n"));
  PeerWatch peers(tuner.ports());
  subscribe_c<PeerWatch, &PeerWatch::on_heartbeat>(
      tuner.lcm, std::string(channel::kHeartbeatPrefix) + ".*", &peers, 100);
  test::StandIn plant(tuner.lcm, tuner.auth, "plant stand-in");
  plant.publish_bytes("FFRIG_HEARTBEAT_PLANT", {1});  // another process: not the one waited for
  testing::internal::CaptureStderr();
  EXPECT_FALSE(peers.wait_for_processes());
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("no heartbeat from ffrig-tuner (on FFRIG_HEARTBEAT_TUNER)"), std::string::npos)
      << err;
  EXPECT_GT(peers.seen_ns(Peer::kPlant), 0);
}

}  // namespace
}  // namespace ffrig::rig
