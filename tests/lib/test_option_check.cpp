// lib/option_check.h: the one wording of every options struct's Validate().

#include "lib/option_check.h"

#include <gtest/gtest.h>

#include <limits>

namespace lvlin {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(OptionCheck, TheFirstFailureIsTheMessage) {
  EXPECT_EQ(OptionCheck().AtLeast("n", 1, 1).Positive("h", 0.5).message(), "");
  EXPECT_EQ(OptionCheck().AtLeast("n", 0, 1).Positive("h", -1).message(), "n must be >= 1, got 0");
  EXPECT_EQ(OptionCheck().Positive("h", 0).message(), "h must be positive, got 0");
  EXPECT_EQ(OptionCheck().Exceeds("ratio", 1, 1).message(), "ratio must exceed 1, got 1");
  EXPECT_EQ(OptionCheck().InOpenClosed("tol", 0.5, 0, 1e-2).message(), "tol must be in (0, 0.01], got 0.5");
  EXPECT_EQ(OptionCheck().InClosed("d", 2, 0, 1).message(), "d must be in [0, 1], got 2");
  EXPECT_EQ(OptionCheck().InClosed("d", 1, 0, 1).InOpenClosed("tol", 1e-2, 0, 1e-2).message(), "");
  EXPECT_EQ(OptionCheck().Require(false, [] { return std::string("a before b"); }).AtLeast("n", 0, 1).message(),
            "a before b");
  bool built = false;
  EXPECT_EQ(OptionCheck().Require(true, [&] { built = true; return std::string("never"); }).message(), "");
  EXPECT_FALSE(built);  // a passing rule builds no message
  EXPECT_EQ(OptionCheck().Nested("margins", "threads must be >= 0, got -1").message(),
            "margins.threads must be >= 0, got -1");
  EXPECT_EQ(OptionCheck().Nested("margins", "").message(), "");
}

TEST(OptionCheck, ANumberThatIsNotFiniteFailsEveryCheck) {
  EXPECT_EQ(OptionCheck().AtLeast("n", kNan, 0).message(), "n must be >= 0, got nan");
  EXPECT_EQ(OptionCheck().Positive("h", std::numeric_limits<double>::infinity()).message(),
            "h must be positive, got inf");
  EXPECT_EQ(OptionCheck().Exceeds("r", kNan, 1).message(), "r must exceed 1, got nan");
  EXPECT_EQ(OptionCheck().InOpenClosed("t", kNan, 0, 1).message(), "t must be in (0, 1], got nan");
  EXPECT_EQ(OptionCheck().InClosed("d", -std::numeric_limits<double>::infinity(), 0, 1).message(),
            "d must be in [0, 1], got -inf");
}

}  // namespace
}  // namespace lvlin
