// The error types of core/include/ffrig/errors.hpp beside ConfigError: an I/O error (a file or
// the bus) and a protocol error (what another process wrote) are Errors, not ConfigErrors, so
// that a catch of ConfigError means a config value; every process's guarded_main catches them
// all alike (one line, exit code 2) and their messages are those of the ConfigErrors they were.
#include "ffrig/errors.hpp"

#include <gtest/gtest.h>

#include <string>
#include <type_traits>

#include "ffrig/regular_file.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/ready_file.hpp"

namespace ffrig {
namespace {

static_assert(std::is_base_of_v<Error, IoError> && std::is_base_of_v<Error, ProtocolError>);
static_assert(!std::is_base_of_v<ConfigError, IoError> &&
              !std::is_base_of_v<ConfigError, ProtocolError>);
static_assert(std::is_base_of_v<IoError, FileError> && std::is_base_of_v<IoError, rig::BusError>);

template <class E, class F>
std::string what_of(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(Errors, AnUnreadableBusUrlIsAnIoError) {
  EXPECT_EQ(what_of<IoError>(
                [] { rig::channel_url("udpm://239.255.76.67:x", rig::channel::kPlantInput); }),
            "cannot read the port of the LCM URL 'udpm://239.255.76.67:x'");
  EXPECT_EQ(what_of<IoError>([] {
              rig::open_bus("nosuchprovider://");
            }).rfind("cannot open the LCM bus 'nosuchprovider://'", 0),
            0u);
}

TEST(Errors, AReadyFileThatCannotBeWrittenIsAnIoErrorNamingIt) {
  EXPECT_EQ(
      what_of<IoError>([] { rig::announce_ready("/nonexistent-ffrig-dir/p.ready", "ffrig-test"); }),
      "cannot write the ready file /nonexistent-ffrig-dir/p.ready.tmp");
}

TEST(Errors, APathThatIsNotARegularFileIsAnIoError) {
  EXPECT_EQ(what_of<IoError>([] { read_regular_file("/", 16); }), "/: is a directory");
}

}  // namespace
}  // namespace ffrig
