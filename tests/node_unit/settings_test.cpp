// The process sections of the config file ([lcm], [controller], [logger], [tuner],
// [plant_sim]): documented defaults, values taken as written, and refusals that name the file,
// the line and the key.
#include "ffrig/rig/settings.hpp"

#include <gtest/gtest.h>

#include "../unit/error_message.hpp"
#include "ffrig/errors.hpp"

namespace ffrig::rig {
namespace {

std::string refusal(const std::string& text) {
  return ffrig::test::error_message<ConfigError>([&] { parse_process_settings(text, "lab.toml"); });
}

TEST(ProcessSettings, AnEmptyFileGivesTheDocumentedDefaults) {
  const ProcessSettings p = parse_process_settings("", "lab.toml");
  EXPECT_EQ(p.lcm.url, "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(p.lcm.heartbeat_period, 0.5);
  EXPECT_EQ(p.controller.clock, ClockMode::kLockstep);
  EXPECT_EQ(p.controller.no_theta, NoThetaPolicy::kRepeat);
  EXPECT_EQ(p.controller.theta_timeout, 10.0);
  EXPECT_FALSE(p.controller.frozen);
  EXPECT_EQ(p.controller.wait_for, (std::vector<std::string>{"plant", "logger", "tuner"}));
  EXPECT_EQ(p.logger.dir, "sessions/%Y%m%d-%H%M%S");
  EXPECT_EQ(p.logger.realtime_priority, 70);
  EXPECT_EQ(p.tuner.realtime_priority, 60);
  EXPECT_EQ(p.plant_sim.realtime_priority, 80);
}

TEST(ProcessSettings, ValuesAreTakenAsWritten) {
  const ProcessSettings p = parse_process_settings(
      "[lcm]\nurl = \"memq://\"\nsession_id = \"00ff\"\nmax_n_theta = 8\n"
      "[controller]\nclock = \"realtime\"\nno_theta = \"stop\"\ntheta_timeout = 2.5\n"
      "frozen = true\nwait_for = [\"plant\"]\n"
      "[logger]\ndir = \"out\"\nrepair_interval = 0.05\n"
      "[tuner]\nmax_file_bytes = 4096\n"
      "[plant_sim]\nlose_y_at = [3, 10]\nstall_ms = 1.5\n",
      "lab.toml");
  EXPECT_EQ(p.lcm.url, "memq://");
  EXPECT_EQ(p.lcm.session_id, "00ff");
  EXPECT_EQ(p.lcm.bounds.max_n_theta, 8);
  EXPECT_EQ(p.controller.clock, ClockMode::kRealtime);
  EXPECT_EQ(p.controller.no_theta, NoThetaPolicy::kStop);
  EXPECT_EQ(p.controller.theta_timeout, 2.5);
  EXPECT_TRUE(p.controller.frozen);
  EXPECT_EQ(p.controller.wait_for, std::vector<std::string>{"plant"});
  EXPECT_EQ(p.logger.dir, "out");
  EXPECT_EQ(p.logger.repair_interval, 0.05);
  EXPECT_EQ(p.tuner.max_file_bytes, 4096);
  EXPECT_EQ(p.plant_sim.lose_y_at, (std::vector<std::int64_t>{3, 10}));
  EXPECT_EQ(p.plant_sim.stall_ms, 1.5);
}

TEST(ProcessSettings, AnUnknownKeyIsRefusedWithFileAndLine) {
  const std::string why = refusal("[controller]\n\ntheta_timout = 3.0\n");
  EXPECT_NE(why.find("lab.toml:3"), std::string::npos) << why;
  EXPECT_NE(why.find("theta_timout"), std::string::npos) << why;
}

TEST(ProcessSettings, OutOfRangeAndWrongNamesAreRefused) {
  EXPECT_NE(refusal("[controller]\nno_theta = \"retry\"\n").find("no_theta"), std::string::npos);
  EXPECT_NE(refusal("[controller]\nfrozen = 1\n").find("frozen"), std::string::npos);
  EXPECT_NE(refusal("[controller]\nwait_for = [\"plotter\"]\n").find("plotter"), std::string::npos);
  EXPECT_NE(refusal("[logger]\nnice = -5\n").find("nice"), std::string::npos);
  EXPECT_NE(refusal("[lcm]\nurl = \"localhost\"\n").find("provider URL"), std::string::npos);
  EXPECT_NE(refusal("[lcm]\nsession_id = \"xyz\"\n").find("session_id"), std::string::npos);
  EXPECT_NE(refusal("[plant_sim]\nlose_u_at = [2.5]\n").find("2.5 is not a sample index"),
            std::string::npos);
}

TEST(ProcessSettings, MaxOverrunsIsRefusedWithTheReason) {
  const std::string why = refusal("[controller]\nmax_overruns = 3\n");
  EXPECT_NE(why.find("max_overruns: removed"), std::string::npos) << why;
}

TEST(ProcessSettings, TheLoggerAndTunerNeverRunAtOrAboveTheLoop) {
  // The loop's priority is the lower of controller and plant: 50 here.
  EXPECT_EQ(refusal("[controller]\nrealtime_priority = 50\n[logger]\nrealtime_priority = 49\n"
                    "[tuner]\nrealtime_priority = 48\n"),
            "");
  const std::string why = refusal(
      "[plant_sim]\nrealtime_priority = 50\n[logger]\nrealtime_priority = 40\n"
      "[tuner]\nrealtime_priority = 50\n");
  EXPECT_NE(why.find("[tuner]"), std::string::npos) << why;
  EXPECT_NE(why.find("50 is not below the loop's SCHED_FIFO priority 50"), std::string::npos)
      << why;
  // 0 means normal priority: always allowed.
  EXPECT_EQ(refusal("[controller]\nrealtime_priority = 0\n[logger]\nrealtime_priority = 0\n"
                    "[tuner]\nrealtime_priority = 0\n"),
            "");
}

}  // namespace
}  // namespace ffrig::rig
