// The nesting bound checked before toml++ parses (toml_depth.hpp): deep keys, tables and arrays
// are refused naming file and line; strings and comments do not count; real configs pass.
#include "ffrig/toml_depth.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>

#include "error_message.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig {
namespace {

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

std::string deep_key(int levels) { return "a" + repeat(".a", levels - 1) + " = 1\n"; }

TEST(TomlDepth, AtTheLimitPassesOneMoreIsRefusedNamingTheLine) {
  EXPECT_EQ(toml_depth_problem(deep_key(64), "f.toml"), "");
  const std::string p = toml_depth_problem("# first\n\n" + deep_key(65), "f.toml");
  EXPECT_NE(p.find("f.toml:3: nested deeper than 64 levels"), std::string::npos) << p;
}

TEST(TomlDepth, HeadersArraysAndInlineTablesCountTogether) {
  // 32 header segments + 33 key segments: 65.
  const std::string header = "[" + deep_key(32).substr(0, 63) + "]\n";
  EXPECT_NE(toml_depth_problem(header + deep_key(33), "f").find("f:2:"), std::string::npos);
  EXPECT_EQ(toml_depth_problem(header + deep_key(32), "f"), "");
  EXPECT_NE(toml_depth_problem("x = " + repeat("[", 70) + "\n", "f"), "");
  EXPECT_EQ(toml_depth_problem("x = " + repeat("[", 60) + repeat("]", 60) + "\n", "f"), "");
  EXPECT_NE(toml_depth_problem("x = " + repeat("{a=", 70) + "1" + repeat("}", 70), "f"), "");
  EXPECT_NE(toml_depth_problem("x = [" + repeat("{a.b=[", 30) + "\n", "f"), "");
  // Arrays of tables, and a multi-line array: the newline inside it does not restart a key.
  EXPECT_EQ(toml_depth_problem("[[a.b]]\nc = 1\nx = [\n  1.5,\n  2.5,\n]\n", "f"), "");
}

TEST(TomlDepth, StringsAndCommentsDoNotCount) {
  const std::string dots = repeat(".a", 200);
  const std::string brackets = repeat("[{", 200);
  for (const std::string& text :
       {"x = \"" + dots + brackets + "\"\n", "x = '" + dots + brackets + "'\n",
        "x = \"\"\"\n" + dots + "\n" + brackets + "\\\"\"\"\"\n",
        "x = '''" + dots + "\n" + brackets + "'''\n", "# " + dots + brackets + "\nx = 1\n",
        "\"" + dots + "\" = 1\n", "['" + dots + "']\ny = 2\n"}) {
    EXPECT_EQ(toml_depth_problem(text, "f"), "") << text.substr(0, 40);
  }
  // After a multi-line string its lines are counted: the deep key is on line 4.
  const std::string p = toml_depth_problem("x = \"\"\"\n\n\"\"\"\n" + deep_key(70), "f");
  EXPECT_NE(p.find("f:4:"), std::string::npos) << p;
}

TEST(TomlDepth, ThePapersConfigPasses) {
  std::ifstream in(default_config_path());
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(text.size(), 1000u);
  EXPECT_EQ(toml_depth_problem(text, "paper.toml"), "");
}

std::string config_error(const std::string& path, const std::vector<std::string>& set = {}) {
  return test::error_message<ConfigError>([&] { rig::load_config(path, set); });
}

TEST(TomlDepth, TheIssuesFileAndSetValueAreConfigErrorsNotACrash) {
  char name[] = "/tmp/ffrig-deep-XXXXXX";
  const int fd = ::mkstemp(name);
  ASSERT_GE(fd, 0);
  ::close(fd);
  const std::string deep = "a" + repeat(".a", 31'000) + "=1\n";  // 62 kB, the issue's file
  std::ofstream(name) << deep;
  const std::string e = config_error(name);
  std::remove(name);
  EXPECT_NE(e.find(std::string(name) + ":1: nested deeper than 64 levels"), std::string::npos)
      << e.substr(0, 200);
  EXPECT_NE(config_error(default_config_path(), {"rig." + repeat("a.", 31'000) + "b=1"})
                .find("nested deeper than 64 levels"),
            std::string::npos);
  EXPECT_NE(config_error(default_config_path(), {"rig.tasks=" + repeat("[", 31'000)})
                .find("nested deeper than 64 levels"),
            std::string::npos);
}

}  // namespace
}  // namespace ffrig
