// The one number formatter of lvlin's printed text (lib/format_number.h):
// significant digits without trailing zeros, round-off printed as the zero
// it stands for, and counts with the right singular or plural.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lib/format_number.h"

namespace lvlin {
namespace {

TEST(FormatNumber, SignificantDigitsShortestForm) {
  EXPECT_EQ(FormatNumber(2.5), "2.5");
  EXPECT_EQ(FormatNumber(1e-12), "1e-12");
  EXPECT_EQ(FormatNumber(0.1 + 0.2), "0.3");  // 10 digits: not 0.30000000000000004
  EXPECT_EQ(FormatNumber(2.546610123, 4), "2.547");  // was "2.54661 s"
  EXPECT_EQ(FormatNumber(47.5, 4), "47.5");
  EXPECT_EQ(FormatNumber(1296917.07, 4), "1.297e+06");
  EXPECT_EQ(FormatNumber(-0.0, 4), "-0");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::quiet_NaN(), 4), "nan");
  EXPECT_EQ(FormatNumber(-HUGE_VAL, 4), "-inf");
}

TEST(FormatNumber, RoundOffOfTheScalePrintsAsZero) {
  // A trimmed residual of 1.3e-33 beside untrimmed rates of order 10.
  EXPECT_EQ(FormatNumber(1.29691707e-33, 4, 9.81), "0");
  EXPECT_EQ(FormatNumber(-3e-15, 4, 10.0), "0");
  // At the threshold kRoundoff * scale it is still zero, just above not.
  EXPECT_EQ(FormatNumber(1e-11, 4, 10.0), "0");
  EXPECT_EQ(FormatNumber(1.1e-11, 4, 10.0), "1.1e-11");
  // A small value of a small scale is a value, not round-off.
  EXPECT_EQ(FormatNumber(1.29691707e-33, 4, 1e-30), "1.297e-33");
  EXPECT_EQ(FormatNumber(0.25, 4, 0.0), "0.25");
  // Nothing finite hides a non-finite value, nor does a non-finite scale.
  EXPECT_EQ(FormatNumber(HUGE_VAL, 4, 1.0), "inf");
  EXPECT_EQ(FormatNumber(1e-20, 4, HUGE_VAL), "1e-20");
}

TEST(FormatNumber, CountsReadAsEnglish) {
  EXPECT_EQ(Counted(1, "input"), "1 input");  // was "1 inputs"
  EXPECT_EQ(Counted(0, "input"), "0 inputs");
  EXPECT_EQ(Counted(3, "state"), "3 states");
  EXPECT_EQ(Counted(1, "entry", "entries"), "1 entry");
  EXPECT_EQ(Counted(2, "entry", "entries"), "2 entries");
  EXPECT_EQ(Counted(-1, "step"), "-1 steps");
}

}  // namespace
}  // namespace lvlin
