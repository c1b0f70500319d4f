// The channel table (rig/channels.hpp): complete and consistent, and the docs' table is the
// program's (ffrig-status --channels prints channels_markdown()).
#include "ffrig/rig/channels.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

namespace ffrig::rig {
namespace {

TEST(ChannelTable, NamesAreUniqueAndTypesAreTheRigsOwn) {
  std::set<std::string> names;
  for (const ChannelInfo& c : kChannels) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_EQ(std::string(c.name).rfind("FFRIG_", 0), 0u) << c.name;
    // Every type is a file of lcmtypes/ (the test knows the list independently).
    static const std::set<std::string> types{
        "plant_input_t",  "plant_output_t",   "servo_block_t",   "task_start_t", "task_end_t",
        "theta_update_t", "theta_decision_t", "tuner_refusal_t", "task_file_t",  "repair_request_t",
        "session_end_t",  "heartbeat_t",      "stage_output_t"};
    EXPECT_TRUE(types.count(c.type)) << c.name << " " << c.type;
  }
  for (const char* p : {"plant", "controller", "logger", "tuner"})
    EXPECT_NE(find_channel(heartbeat_channel(p)), nullptr) << p;
}

TEST(ChannelTable, PerSampleChannelsFitTheSmallStringBuffer) {
  // LCM's std::string of the channel name must not allocate in the control loop.
  int per_sample = 0;
  for (const ChannelInfo& c : kChannels)
    if (c.rate == ChannelRate::kPerSample) {
      ++per_sample;
      EXPECT_LE(std::string(c.name).size(), 15u) << c.name;
    }
  EXPECT_EQ(per_sample, 4);  // u, y, a multi-axis stage's y, servo blocks
  EXPECT_TRUE(per_sample_channel("FFRIG_SERVO_BLK"));
  EXPECT_FALSE(per_sample_channel("FFRIG_SERVO"));  // task files only: no channel of the bus
  EXPECT_FALSE(per_sample_channel("FFRIG_TASK_END"));
  EXPECT_FALSE(per_sample_channel("FFRIG_JUNK"));
}

TEST(ChannelTable, TheRegexMatchesTheTableAndNothingElse) {
  const std::string re = channels_regex();
  EXPECT_EQ(re.front(), '(');
  EXPECT_NE(re.find("|FFRIG_HEARTBEAT_TUNER)"), std::string::npos) << re;
  EXPECT_EQ(re.find("FFRIG_.*"), std::string::npos) << re;
}

TEST(ChannelTable, JsonHasARowPerChannel) {
  const nlohmann::json j = channels_json();
  ASSERT_EQ(j.size(), kChannels.size());
  EXPECT_EQ(j[1]["channel"], "FFRIG_PLANT_Y");
  EXPECT_EQ(j[1]["type"], "plant_output_t");
  EXPECT_EQ(j[1]["publisher"], "ffrig-plant");
}

TEST(ChannelTable, DocsHoldTheProgramsTable) {
  // docs/rig/channels.md includes this file; scripts/docs.sh writes it from the program.
  const std::string path = std::string(FFRIG_SOURCE_DIR) + "/docs/generated/channels.txt";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), channels_markdown())
      << path << " differs from the program's channel table: run scripts/docs.sh (it writes the "
      << "output of build/bin/ffrig-status --channels there)";
}

}  // namespace
}  // namespace ffrig::rig
