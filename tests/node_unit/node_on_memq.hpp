// The fixture a node's unit test starts from: the memq:// instance the node and the test's
// stand-ins share (memq_bus.hpp), the tests' key, the paper's setup as the config and the node's
// heartbeat (not started). A test adds its stand-ins and its own config lines.
#pragma once

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "../rig_unit/test_auth.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/settings.hpp"
#include "ffrig/rig_config.hpp"
#include "memq_bus.hpp"

namespace ffrig::rig::test {

class NodeOnMemq : public ::testing::Test {
 protected:
  /// @param role the node's process: "plant", "logger", "tuner"
  explicit NodeOnMemq(const char* role) : heartbeat_("memq://", role, 10.0, auth_) {
    config_.path = "node-test.toml";
    config_.rig = paper_setup();
  }

  lcm::LCM lcm_{"memq://"};
  LoadedConfig config_;
  AuthSettings auth_ = test_auth();
  Heartbeat heartbeat_;
};

}  // namespace ffrig::rig::test
