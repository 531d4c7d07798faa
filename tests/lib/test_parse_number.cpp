// The one reader of numbers in data files (lib/parse_number.h): the whole
// field or nothing, blanks and one '+' allowed, nan and inf only on request.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "lib/parse_number.h"

namespace lvlin {
namespace {

TEST(ParseNumber, ReadsTheWholeFieldWithBlanksAndOnePlus) {
  double v = 0;
  EXPECT_TRUE(ParseDouble(" +1.5E-03 ", v));
  EXPECT_EQ(v, 1.5e-3);
  EXPECT_TRUE(ParseDouble("\t-2.75\r\n", v));  // a punch card's field, a CSV cell with CR
  EXPECT_EQ(v, -2.75);
  EXPECT_TRUE(ParseDouble(".5", v));
  EXPECT_EQ(v, 0.5);
  EXPECT_TRUE(ParseDouble("7.", v));
  EXPECT_EQ(v, 7.0);
  EXPECT_TRUE(ParseDouble("-0", v));
  EXPECT_TRUE(std::signbit(v));
}

TEST(ParseNumber, SeventeenDigitsReadBackBitForBit) {
  double v = 0;
  ASSERT_TRUE(ParseDouble("0.10000000000000001", v));
  EXPECT_EQ(v, 0.1);
  ASSERT_TRUE(ParseDouble("6.0554544523933395e-06", v));
  EXPECT_EQ(v, 6.0554544523933395e-06);
  ASSERT_TRUE(ParseDouble("4.9406564584124654e-324", v));  // the smallest subnormal
  EXPECT_EQ(v, std::numeric_limits<double>::denorm_min());
}

TEST(ParseNumber, AnythingElseInTheFieldIsNotANumber) {
  double v = 0;
  for (const char* text : {"", "   ", "+", "-", "1.5E-03x", "1 2", "1,5", "+-1", "++1", "0x10", "e5", "1e999",
                           "- 1", "abc"})
    EXPECT_FALSE(ParseDouble(text, v)) << "'" << text << "'";
}

TEST(ParseNumber, NanAndInfOnlyWhenTheCallerAsks) {
  double v = 0;
  for (const char* text : {"nan", "inf", "-inf", "+inf", "Infinity", "NAN"}) {
    EXPECT_FALSE(ParseDouble(text, v)) << text;
    EXPECT_TRUE(ParseDouble(text, v, NonFinite::kAccept)) << text;
    EXPECT_FALSE(std::isfinite(v)) << text;
  }
  ASSERT_TRUE(ParseDouble(" -inf ", v, NonFinite::kAccept));
  EXPECT_EQ(v, -HUGE_VAL);
  EXPECT_TRUE(ParseDouble("3", v, NonFinite::kAccept));
  EXPECT_EQ(v, 3.0);
}

}  // namespace
}  // namespace lvlin
