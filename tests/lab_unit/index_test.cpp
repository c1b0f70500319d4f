// index.json's one writer and reader (records/index.hpp): both shapes of an entry survive the
// round trip through the file's text, and a file that is not an index is refused with where.
#include "ffrig/records/index.hpp"

#include <gtest/gtest.h>

#include <ffrig_lcm/task_end_t.hpp>

namespace ffrig::records {
namespace {

using nlohmann::json;

IndexEntry logged_entry() {
  IndexEntry e;
  e.task = 3;
  e.file = "task_0003.lcmlog";
  LoggedTask l;
  l.theta = {16.0, 1e-5};
  l.samples = 6000;
  l.servo_samples = 5990;
  l.missing = 10;
  l.missing_ranges = {{100, 104}, {200, 204}};
  l.duplicates = 1;
  l.exact_duplicates = 2;
  l.repaired = 4;
  l.repair_requests = 5;
  l.events = 96;
  l.tuner_accepts = false;
  e.logged = l;
  e.complete = false;
  e.problem = "1 servo samples duplicated with other content";
  e.checksum_fnv1a64 = "2d7e6f337edbccc9";
  e.status = ffrig_lcm::task_end_t::STATUS_PLANT_SILENT;
  e.reason = "plant silent";
  return e;
}

IndexEntry adopted_entry() {  // as the logger enters a .part file after a restart
  IndexEntry e;
  e.task = 4;
  e.file = "task_0004.lcmlog.part";
  e.problem = e.reason = "the logger stopped during the task";
  e.checksum_fnv1a64 = "4c81c890acd171eb";
  return e;
}

TEST(Index, BothShapesRoundTripThroughTheText) {
  const SessionIndex index{"/s", "/s/rig.toml", {logged_entry(), adopted_entry()}};
  const std::string text = index_text(index);
  const SessionIndex back = parse_index(text, "index.json");
  ASSERT_EQ(back.tasks.size(), 2u);
  EXPECT_EQ(index_text(back), text);  // every field read back
  EXPECT_EQ(back.dir, "/s");
  ASSERT_TRUE(back.tasks[0].logged);
  EXPECT_EQ(back.tasks[0].logged->missing_ranges[1],
            (std::pair<std::int64_t, std::int64_t>{200, 204}));
  EXPECT_EQ(back.tasks[0].status, ffrig_lcm::task_end_t::STATUS_PLANT_SILENT);
  EXPECT_FALSE(back.tasks[1].logged);
  EXPECT_FALSE(back.tasks[1].status);
}

TEST(Index, TheFileSpellsItAsBefore) {
  // The keys and values the logger wrote before there was a type (the docs and the readers
  // depend on them): an adopted entry has no theta and says "no task end".
  const json a = to_json(adopted_entry());
  EXPECT_EQ(a, json::parse(R"({"task": 4, "file": "task_0004.lcmlog.part", "complete": false,
      "failed": false, "status": "no task end", "usable": false,
      "problem": "the logger stopped during the task",
      "reason": "the logger stopped during the task", "checksum_fnv1a64": "4c81c890acd171eb"})"));
  const json l = to_json(logged_entry());
  EXPECT_EQ(l["status"], 1);
  EXPECT_EQ(l["missing_ranges"], json::parse("[[100, 104], [200, 204]]"));
  EXPECT_EQ(l.size(), 20u);
}

TEST(Index, ARefusedFileSaysWhereAndWhat) {
  json j = to_json(SessionIndex{"/s", "/s/rig.toml", {logged_entry(), adopted_entry()}});
  j["tasks"][1].erase("file");
  try {
    parse_index(j.dump(), "/s/index.json");
    FAIL() << "an entry without a file was taken";
  } catch (const RecordError& e) {
    EXPECT_STREQ(e.what(), "/s/index.json: tasks[1] (task 4): no \"file\"");
  }
  j["tasks"][1]["file"] = "f";
  j["tasks"][0]["status"] = "done";
  EXPECT_THROW(parse_index(j.dump(), "i"), RecordError);
  j["tasks"][0]["status"] = 0;
  j["tasks"][0]["samples"] = "many";
  try {
    parse_index(j.dump(), "i");
    FAIL() << "a count that is a string was taken";
  } catch (const RecordError& e) {
    EXPECT_STREQ(e.what(), "i: tasks[0] (task 3): \"samples\" is string, not what the schema says");
  }
  EXPECT_THROW(parse_index("{\"tasks\": 3}", "i"), RecordError);
  EXPECT_THROW(parse_index("not json", "i"), RecordError);
}

}  // namespace
}  // namespace ffrig::records
