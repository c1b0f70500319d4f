// enum_names.hpp: a value's name, a name's value and the list of valid names in the refusal all
// come from one table; the core's tables print and parse every value of their enums.
#include "ffrig/enum_names.hpp"

#include <gtest/gtest.h>

#include "ffrig/stop_rule.hpp"
#include "ffrig/update_limits.hpp"

namespace ffrig {
namespace {

enum class Colour { kRed, kGreen, kBlue };
constexpr EnumName<Colour> kColourNames[] = {{Colour::kRed, "red"}, {Colour::kGreen, "green"}};

TEST(EnumNames, NamesParsesAndListsFromTheSameRows) {
  EXPECT_STREQ(name_in(kColourNames, Colour::kGreen), "green");
  EXPECT_STREQ(name_in(kColourNames, Colour::kBlue), "?");  // no row: the fallback
  EXPECT_STREQ(name_in(kColourNames, Colour::kBlue, "none"), "none");
  EXPECT_EQ(parse_in(kColourNames, "red", "colour"), Colour::kRed);
  EXPECT_EQ(names_in(kColourNames), (std::vector<std::string>{"red", "green"}));
  try {
    parse_in(kColourNames, "Red", "colour");
    ADD_FAILURE() << "a name no row holds was parsed";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "unknown colour 'Red' (valid: red, green)");
  }
}

TEST(EnumNames, TheCoresEnumsRoundTripThroughTheirNames) {
  for (StopPolicy p : {StopPolicy::kNever, StopPolicy::kKeep, StopPolicy::kEnd})
    EXPECT_EQ(parse_stop_policy(stop_policy_name(p)), p) << stop_policy_name(p);
  for (SignConstraint s :
       {SignConstraint::kAny, SignConstraint::kPositive, SignConstraint::kNegative})
    EXPECT_EQ(parse_sign(sign_name(s)), s) << sign_name(s);
  try {
    parse_sign("up");
    ADD_FAILURE() << "sign 'up' was parsed";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "unknown sign 'up' (valid: any, positive, negative)");
  }
}

}  // namespace
}  // namespace ffrig
