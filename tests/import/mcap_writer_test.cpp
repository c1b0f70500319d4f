// The MCAP writer's own checks (the format itself is read back by Foxglove's @mcap/core in
// tests/integration/test_export_mcap.py): the magic at both ends, the footer pointing at the
// summary, chunks cut at the size asked for, and the refusals (an unknown channel or schema,
// a file that cannot be written), each naming what was wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "ffrig/import/mcap_writer.hpp"

namespace ffrig::import {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint64_t u64_at(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
  return v;
}

TEST(McapWriter, WritesMagicSummaryAndChunks) {
  const std::string path = (fs::path(::testing::TempDir()) / "ffrig_mcap_writer.mcap").string();
  McapWriter w(path, "test", 256);  // small chunks: several for 100 messages
  const auto schema = w.add_json_schema("t.Value", R"({"type":"object"})");
  const auto a = w.add_json_channel("/a", schema);
  const auto b = w.add_json_channel("/b", schema);
  EXPECT_EQ(schema, 1);
  EXPECT_EQ(a, 1);
  EXPECT_EQ(b, 2);
  for (int i = 0; i < 100; ++i) w.write(i % 3 ? a : b, 1000u * i, R"({"v":1})");
  w.finish();
  EXPECT_EQ(w.message_counts().at(a), 66u);
  EXPECT_EQ(w.message_counts().at(b), 34u);

  const std::string f = slurp(path);
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_GT(f.size(), 2 * magic.size() + 29);
  EXPECT_EQ(f.substr(0, 8), magic);
  EXPECT_EQ(f.substr(f.size() - 8), magic);
  // Footer: opcode 0x02, length 20, summary_start, summary_offset_start, crc; then the magic.
  const std::size_t footer = f.size() - 8 - 29;
  EXPECT_EQ(f[footer], '\x02');
  EXPECT_EQ(u64_at(f, footer + 1), 20u);
  const std::uint64_t summary = u64_at(f, footer + 9), offsets = u64_at(f, footer + 17);
  ASSERT_LT(summary, offsets);
  ASSERT_LT(offsets, footer);
  EXPECT_EQ(f[summary], '\x03');  // the summary starts with the schemas
  EXPECT_EQ(f[offsets], '\x0E');  // the summary offsets follow it
  // 100 messages of ~40 bytes in chunks of 256 bytes: more than ten chunks, counted by walking
  // the data section's records (opcode, uint64 length, content).
  std::size_t at = 8, chunks = 0;
  while (at < summary) {
    chunks += f[at] == '\x06';
    at += 9 + u64_at(f, at + 1);
  }
  EXPECT_EQ(at, summary) << "the records end where the summary starts";
  EXPECT_GE(chunks, 10u);
}

TEST(McapWriter, RefusesUnknownIdsAndUnwritableFiles) {
  const std::string path = (fs::path(::testing::TempDir()) / "ffrig_mcap_refusals.mcap").string();
  McapWriter w(path, "test");
  EXPECT_THROW(w.add_json_channel("/a", 1), McapError);  // no schema 1 yet
  const auto schema = w.add_json_schema("t.Value", "{}");
  w.add_json_channel("/a", schema);
  try {
    w.write(2, 0, "{}");
    FAIL() << "a message on channel 2 was written";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("channel 2"), std::string::npos) << e.what();
  }
  try {
    McapWriter bad("/nonexistent-folder/x.mcap", "test");
    FAIL() << "an unwritable file was opened";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/x.mcap"), std::string::npos);
  }
}

}  // namespace
}  // namespace ffrig::import
