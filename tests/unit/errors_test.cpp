// The core's error types (errors.hpp): each message names what was wrong and where, and keeps the
// numbers a caller needs; every one is an ffrig::Error, so one handler catches them all.
#include "ffrig/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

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

}  // namespace
}  // namespace ffrig
