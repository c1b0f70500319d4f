// LCM's generated C++ structs have no constructor: a message declared `ffrig_lcm::X_t m;` holds
// whatever the stack held, and a field its builder forgets goes on the bus as garbage (a test's
// stand-in task_end_t once carried a random `status`, so the logger closed the task as "stopped
// early" about 1 run in 6). Every message object in the sources is value-initialised (`{}`).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

/// "file:line: text" of each message declared without an initialiser (`ffrig_lcm::NAME_t VAR;`).
std::vector<std::string> uninitialised_messages(const fs::path& dir) {
  static const std::regex declaration(R"(ffrig_lcm::[a-z0-9_]+_t\s+[A-Za-z0-9_]+\s*;)");
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const auto ext = entry.path().extension();
    if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
    std::ifstream in(entry.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      if (std::regex_search(line, declaration))
        found.push_back(entry.path().string() + ":" + std::to_string(n) + ": " + line);
  }
  return found;
}

TEST(MessageInit, TheRegexFindsAnUninitialisedDeclaration) {
  // The check itself: a file with one bad and one good declaration yields exactly the bad one.
  const fs::path dir = fs::path(::testing::TempDir()) / "ffrig-message-init";
  fs::create_directories(dir);
  // (Split so that this line is not itself a finding.)
  std::ofstream(dir / "x.cpp") << "ffrig_lcm::task_end_t"
                                  " end;\nffrig_lcm::task_end_t ok{};\n";
  const auto found = uninitialised_messages(dir);
  fs::remove_all(dir);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NE(found[0].find("x.cpp:1:"), std::string::npos) << found[0];
}

TEST(MessageInit, EveryMessageInTheSourcesIsValueInitialised) {
  std::vector<std::string> found;
  for (const char* d :
       {"rig", "plant_sim", "controller", "logger", "tuner", "lab", "tests", "fuzz"}) {
    const fs::path dir = fs::path(FFRIG_SOURCE_DIR) / d;
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    for (auto& f : uninitialised_messages(dir)) found.push_back(std::move(f));
  }
  std::ostringstream list;
  for (const auto& f : found) list << "\n  " << f;
  EXPECT_TRUE(found.empty()) << "declare these with {}:" << list.str();
}

}  // namespace
