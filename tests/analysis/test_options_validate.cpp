// The numerical options validate themselves (lib/option_check.h): the
// defaults pass, a bad field is named with its value, and the searches that
// take the options refuse them with std::invalid_argument naming the search.

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "analysis/csi.h"
#include "analysis/frequency_response.h"
#include "analysis/margins.h"
#include "lib/linear_model.h"
#include "tests/analysis/lti_builders.h"
#include "tests/utilities/input_error.h"

namespace lvlin {
namespace {

using testing::InvalidArgumentOf;

// L = 2 / (s + 1).
LinearModel FirstOrderLoop() { return testing::FromPolynomials({2.0}, {1.0, 1.0}); }

TEST(OptionsValidate, MarginOptionsNameTheirFirstBadField) {
  EXPECT_EQ(MarginOptions{}.Validate(), "");
  MarginOptions o;
  o.points_per_decade = 0;
  EXPECT_EQ(o.Validate(), "points_per_decade must be >= 1, got 0");
  o = {};
  o.min_freq_rad_s = 10;
  o.max_freq_rad_s = 1;
  EXPECT_EQ(o.Validate(), "min_freq_rad_s (10) must be below max_freq_rad_s (1)");
  o = {};
  o.rel_tol_freq = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(o.Validate(), "rel_tol_freq must be in (0, 0.01], got nan");
  o = {};
  o.threads = -1;
  EXPECT_EQ(InvalidArgumentOf([&] { ComputeLoopMargins(FirstOrderLoop(), 0, 0, 1.0, o); }),
            "ComputeLoopMargins: threads must be >= 0, got -1");
  EXPECT_NO_THROW(ComputeLoopMargins(FirstOrderLoop(), 0, 0, 1.0, MarginOptions{}));
}

TEST(OptionsValidate, CsiOptionsNameTheirOwnAndTheirMarginsFields) {
  EXPECT_EQ(CsiOptions{}.Validate(), "");
  CsiOptions o;
  o.window_ratio = 1.0;
  EXPECT_EQ(o.Validate(), "window_ratio must exceed 1, got 1");
  o = {};
  o.margins.mode_halfwidths = -2;
  EXPECT_EQ(o.Validate(), "margins.mode_halfwidths must be positive, got -2");
  o = {};
  o.max_log_step = 0;
  const LinearModel m = FirstOrderLoop();
  EXPECT_EQ(InvalidArgumentOf([&] {
              AnalyzeCsi(m, 0, 0, 1.0, {}, CsiCriteria{}, o, ComputeLoopMargins(m, 0, 0, 1.0, MarginOptions{}));
            }),
            "AnalyzeCsi: max_log_step must be in (0, 0.1], got 0");
}

TEST(OptionsValidate, FrequencyResponseOptionsAreCheckedByTheEvaluator) {
  EXPECT_EQ(FrequencyResponseOptions{}.Validate(), "");
  FrequencyResponseOptions o;
  o.sparse_max_density = 2;
  EXPECT_EQ(o.Validate(), "sparse_max_density must be in [0, 1], got 2");
  o = {};
  o.bordered_max_block = 0;
  EXPECT_EQ(InvalidArgumentOf([&] { FrequencyResponseEvaluator(FirstOrderLoop(), o); }),
            "FrequencyResponseEvaluator: bordered_max_block must be >= 1, got 0");
  EXPECT_EQ(InvalidArgumentOf([&] { ComputeBodes(FirstOrderLoop(), {}, {1.0}, o); }),
            "FrequencyResponseEvaluator: bordered_max_block must be >= 1, got 0");
}

}  // namespace
}  // namespace lvlin
