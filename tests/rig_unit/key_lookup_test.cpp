// Where the bus key is found (key_lookup.hpp): the order, what each place says when it has no
// key, a found key of another owner passed over, and an unusable found key an error naming
// where it was found (never replaced by the next place's).
#include "ffrig/rig/key_lookup.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

// An environment variable set for one test and restored after it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      setenv(name, value, 1);
    else
      unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      setenv(name_, old_->c_str(), 1);
    else
      unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

class KeyLookup : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("ffrig-key-lookup-" + std::to_string(getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "home");
    fs::create_directories(root_ / "session");
  }
  void TearDown() override { fs::remove_all(root_); }
  std::string key(const fs::path& where) {
    fs::create_directories(where.parent_path());
    create_key_file(where.string());
    return where.string();
  }
  std::string path(const std::string& p) const { return (root_ / p).string(); }
  void write(const std::string& p, const std::string& text) const {
    std::ofstream(root_ / p) << text;
  }

  fs::path root_;
};

TEST_F(KeyLookup, TakesTheFirstPlaceThatHasAKeyInTheStatedOrder) {
  ScopedEnv home("HOME", path("home").c_str());
  ScopedEnv env("FFRIG_KEY_FILE", nullptr);
  const std::string task = path("session/task_0003.lcmlog");
  write("session/task_0003.lcmlog", "");
  LcmSettings lcm;
  AuthOptions cli;
  const std::string home_key = key(root_ / "home/.config/ffrig/bus.key");
  EXPECT_EQ(find_key_file(lcm, cli, "paper.toml", {task}).path, home_key);  // 5
  const std::string env_key = key(root_ / "env.key");
  {
    ScopedEnv set("FFRIG_KEY_FILE", env_key.c_str());
    EXPECT_EQ(find_key_file(lcm, cli, "paper.toml", {task}).where, "$FFRIG_KEY_FILE");  // 4
    const std::string session_key = key(root_ / "session.key");
    write("session/rig.toml", "[lcm]\nkey_file = \"" + session_key + "\"\n");
    const FoundKeyFile beside = find_key_file(lcm, cli, "paper.toml", {task});  // 3
    EXPECT_EQ(beside.path, session_key);
    EXPECT_EQ(beside.where, "[lcm] key_file of " + path("session/rig.toml") + " beside " + task);
    // A relative key_file is the rig.toml's folder's.
    write("session/rig.toml", "[lcm]\nkey_file = \"../session.key\"\n");
    EXPECT_EQ(find_key_file(lcm, cli, "paper.toml", {task}).path, session_key);
    lcm.key_file = "named.key";  // 2
    EXPECT_EQ(find_key_file(lcm, cli, "paper.toml", {task}).where, "[lcm] key_file of paper.toml");
    cli.key_file = "given.key";  // 1
    EXPECT_EQ(find_key_file(lcm, cli, "paper.toml", {task}).path, "given.key");
  }
}

TEST_F(KeyLookup, NoKeyAnywhereListsEveryPlaceAndWhy) {
  ScopedEnv home("HOME", path("home").c_str());
  ScopedEnv env("FFRIG_KEY_FILE", nullptr);
  write("session/rig.toml", "[lcm]\nkey_file = \"\"\n");
  try {
    find_key_file({}, {}, "paper.toml",
                  {path("session/task_0000.lcmlog"), path("elsewhere/task_0001.lcmlog")});
    FAIL() << "a key was found";
  } catch (const AuthError& e) {
    const std::string m = e.what();
    for (const std::string& part : std::vector<std::string>{
             "no key for the bus; looked in, in this order:\n  1. --key-file: not given",
             "\n  2. [lcm] key_file of paper.toml: empty",
             "\n  3. [lcm] key_file of " + path("session/rig.toml") + " beside " +
                 path("session/task_0000.lcmlog") + ": empty",
             "\n  4. [lcm] key_file of " + path("elsewhere/rig.toml") + " beside " +
                 path("elsewhere/task_0001.lcmlog") + ": no rig.toml there",
             "\n  5. $FFRIG_KEY_FILE: not set",
             "\n  6. " + path("home") + "/.config/ffrig/bus.key: no such file",
             "or --insecure if every host on the bus is trusted"})
      EXPECT_NE(m.find(part), std::string::npos) << part << "\nin\n" << m;
  }
}

TEST_F(KeyLookup, AFoundKeyOfAnotherOwnerIsPassedOver) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to give a file to another user";
  ScopedEnv home("HOME", path("home").c_str());
  ScopedEnv env("FFRIG_KEY_FILE", nullptr);
  const std::string foreign = key(root_ / "foreign.key");
  ASSERT_EQ(chown(foreign.c_str(), 12345, 12345), 0);
  write("session/rig.toml", "[lcm]\nkey_file = \"" + foreign + "\"\n");
  const std::string home_key = key(root_ / "home/.config/ffrig/bus.key");
  EXPECT_EQ(find_key_file({}, {}, "paper.toml", {path("session/task_0000.lcmlog")}).path, home_key);
  fs::remove(home_key);
  try {
    find_key_file({}, {}, "paper.toml", {path("session/task_0000.lcmlog")});
    FAIL() << "a foreign key was taken";
  } catch (const AuthError& e) {
    EXPECT_NE(std::string(e.what()).find("names " + foreign + ": owned by uid 12345"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(KeyLookup, AnUnusableFoundKeyIsAnErrorNamingWhereItWasFound) {
  ScopedEnv home("HOME", path("home").c_str());
  ScopedEnv env("FFRIG_KEY_FILE", nullptr);
  const std::string home_key = key(root_ / "home/.config/ffrig/bus.key");
  chmod(home_key.c_str(), 0644);
  try {
    auth_settings({}, {}, "paper.toml", {});
    FAIL() << "a key readable by others was used";
  } catch (const AuthError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("mode 0644"), std::string::npos) << m;
    EXPECT_NE(m.find("(the bus key of " + home_key + ")"), std::string::npos) << m;
  }
  chmod(home_key.c_str(), 0600);
  EXPECT_TRUE(auth_settings({}, {}, "paper.toml", {}).secure());
  AuthOptions insecure;
  insecure.insecure = true;
  EXPECT_FALSE(auth_settings({}, insecure, "paper.toml", {}).secure());
}

TEST_F(KeyLookup, ABrokenOrHugeRigTomlBesideAFileIsNoKey) {
  ScopedEnv home("HOME", path("home").c_str());
  ScopedEnv env("FFRIG_KEY_FILE", nullptr);
  write("session/rig.toml", "[lcm\nkey_file = 3");
  const std::string home_key = key(root_ / "home/.config/ffrig/bus.key");
  EXPECT_EQ(find_key_file({}, {}, "paper.toml", {path("session/t.lcmlog")}).path, home_key);
  write("session/rig.toml", std::string(2 << 20, '#'));
  EXPECT_THROW(key_file_named_by(path("session/rig.toml")), AuthError);
}

}  // namespace
}  // namespace ffrig::rig
