// The error types (core/include/ffrig/errors.hpp): each message names what was wrong and where,
// and keeps the numbers a caller needs; every one is an ffrig::Error, so one handler catches them
// all. An I/O error (a file or the bus) and a protocol error (what another process wrote) are
// Errors, not ConfigErrors, so that a catch of ConfigError means a config value; every process's
// guarded_main catches them all alike (one line, exit code 2).
#include "ffrig/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <type_traits>

#include "ffrig/regular_file.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_error.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/ready_file.hpp"

namespace ffrig {
namespace {

TEST(Errors, NonFiniteDataNamesTheSignalAndTheFirstBadSample) {
  const NonFiniteDataError e("y", 1234, NAN);
  EXPECT_STREQ(e.what(), "signal 'y' holds a non-finite value (nan) at sample 1234");
  EXPECT_EQ(e.signal(), "y");
  EXPECT_EQ(e.sample(), 1234);
  EXPECT_STREQ(NonFiniteDataError("u", 0, -INFINITY).what(),
               "signal 'u' holds a non-finite value (-inf) at sample 0");
}

TEST(Errors, IllConditionedSaysWhatAndKeepsTheConditionNumber) {
  const IllConditionedError e("task 3, prop", 1.234e12);
  EXPECT_EQ(std::string(e.what()),
            "task 3, prop: R_N is singular or ill-conditioned (condition number 1.23e+12 of the "
            "scaled R_N); the data do not excite the basis functions");
  EXPECT_EQ(e.condition_number(), 1.234e12);
}

TEST(Errors, UnstableFilterNamesTheFilterAndItsLargestPole) {
  const UnstableFilterError e("(Cfb + Cff)^-1", 1.25);
  EXPECT_STREQ(e.what(), "filter (Cfb + Cff)^-1 is unstable: largest pole magnitude 1.250000 >= 1");
  EXPECT_EQ(e.max_pole_magnitude(), 1.25);
}

TEST(Errors, EveryErrorIsAnFfrigErrorAndARuntimeError) {
  auto caught = [](auto thrown) {
    try {
      throw thrown;
    } catch (const Error& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(caught(ConfigError("bad key")), "bad key");
  EXPECT_EQ(caught(LengthMismatchError("r and y")), "r and y");
  EXPECT_EQ(caught(NonFiniteDataError("e", 2, NAN)).rfind("signal 'e'", 0), 0u);
  EXPECT_THROW(throw IllConditionedError("x", 1.0), std::runtime_error);
}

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
