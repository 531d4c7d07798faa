#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "lib/errors.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/non_finite.h"
#include "lib/statistics.h"

namespace lvlin {
namespace {

using testing::kInf;
using testing::kNaN;

// values 3 1 4 1 5 9 2 6 (samples 0..7), sorted x = 1 1 2 3 4 5 6 9, n = 8.
const std::vector<double> kDigits = {3, 1, 4, 1, 5, 9, 2, 6};

using testing::InputErrorOf;

// Type 7 (numpy.percentile's default): h = (p/100)(n - 1) = 7 p / 100,
// j = floor(h), g = h - j, P = x_j + g (x_{j+1} - x_j):
//   p = 0     h = 0      -> x_0 = 1
//   p = 10    h = 0.7    -> x_0 + 0.7 (x_1 - x_0) = 1 + 0.7 * 0 = 1
//   p = 25    h = 1.75   -> x_1 + 0.75 (x_2 - x_1) = 1 + 0.75 = 1.75
//   p = 37.5  h = 2.625  -> x_2 + 0.625 (x_3 - x_2) = 2.625
//   p = 50    h = 3.5    -> x_3 + 0.5 (x_4 - x_3) = 3.5
//   p = 75    h = 5.25   -> x_5 + 0.25 (x_6 - x_5) = 5.25
//   p = 90    h = 7 * 0.9, which rounds to the double nearest 6.3, i.e.
//             6.29999999999999982..., g = 0.29999999999999982 ->
//             6 + 3 g = 6.8999999999999995 (numpy prints the same)
//   p = 100   h = 7      -> x_7 = 9
TEST(Statistics, PercentilesMatchNumpyLinear) {
  const std::vector<double> p = {0, 10, 25, 37.5, 50, 75, 90, 100};
  const std::vector<double> expected = {1, 1, 1.75, 2.625, 3.5, 5.25, 6.8999999999999995, 9};
  EXPECT_EQ(Percentiles(kDigits, p), expected);
  // One value: every percentile is that value.
  EXPECT_EQ(Percentiles(std::vector<double>{4.5}, p), std::vector<double>(p.size(), 4.5));
}

// mean 31/8 = 3.875; squared deviations sum to 52.875, so
// s = sqrt(52.875 / 7) = 2.748376143938713.
TEST(Statistics, SummaryOfHandCheckedColumn) {
  const std::vector<double> p = {50};
  const SummaryStatistics s = Summarize(kDigits, p);
  EXPECT_EQ(s.count, 8u);
  EXPECT_EQ(s.skipped_nan, 0u);
  EXPECT_EQ(s.mean, 3.875);
  EXPECT_NEAR(s.std_dev, 2.748376143938713, 1e-15);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.min_sample, 1u);  // first of the two 1s (samples 1 and 3)
  EXPECT_EQ(s.max, 9.0);
  EXPECT_EQ(s.max_sample, 5u);
  EXPECT_EQ(s.percentiles, std::vector<double>{3.5});
}

// NaN (a failed sample) is skipped and counted; positions stay sample indices.
TEST(Statistics, SkipsNanAndKeepsSampleIndices) {
  const std::vector<double> with_nan = {kNaN, 3, 1, 4, kNaN, 1, 5, 9, 2, 6};
  const SummaryStatistics s = Summarize(with_nan);
  EXPECT_EQ(s.count, 8u);
  EXPECT_EQ(s.skipped_nan, 2u);
  EXPECT_EQ(s.mean, 3.875);
  EXPECT_EQ(s.min_sample, 2u);
  EXPECT_EQ(s.max_sample, 7u);
  EXPECT_EQ(Percentiles(with_nan, std::vector<double>{25}), std::vector<double>{1.75});
  // Explicit sample indices (e.g. the succeeded samples of a shard).
  const std::vector<std::uint64_t> ids = {100, 101, 102, 103, 104, 105, 106, 107};
  const SummaryStatistics t = Summarize(kDigits, {}, ids);
  EXPECT_EQ(t.min_sample, 101u);
  EXPECT_EQ(t.max_sample, 105u);
  EXPECT_THROW(Summarize(kDigits, {}, std::vector<std::uint64_t>{1, 2}), std::invalid_argument);
}

TEST(Statistics, SingleValueAndInfinity) {
  const SummaryStatistics one = Summarize(std::vector<double>{2.5});
  EXPECT_EQ(one.mean, 2.5);
  EXPECT_TRUE(std::isnan(one.std_dev));  // n - 1 = 0
  // An infinite gain margin: max and the upper percentiles are inf, not NaN.
  const std::vector<double> margins = {6.0, kInf, 12.0};
  const std::vector<double> p = {0, 50, 75, 100};
  const SummaryStatistics s = Summarize(margins, p);
  EXPECT_EQ(s.max, kInf);
  EXPECT_EQ(s.max_sample, 1u);
  EXPECT_EQ(s.percentiles, (std::vector<double>{6, 12, kInf, kInf}));
  EXPECT_EQ(Percentiles(std::vector<double>{-kInf, 1.0}, std::vector<double>{50}), std::vector<double>{-kInf});
}

TEST(Statistics, Messages) {
  EXPECT_EQ(InputErrorOf([] { Summarize(std::vector<double>{}); }), "no values to summarize: the column is empty");
  EXPECT_EQ(InputErrorOf([] { Summarize(std::vector<double>{kNaN, kNaN, kNaN}); }),
            "no values to summarize: 3 of 3 are NaN");
  EXPECT_EQ(InputErrorOf([] { Percentiles(kDigits, std::vector<double>{101}); }),
            "percentile must be in [0, 100], got 101");
  EXPECT_EQ(InputErrorOf([] { Percentiles(kDigits, std::vector<double>{-0.5}); }),
            "percentile must be in [0, 100], got -0.5");
  EXPECT_EQ(InputErrorOf([] { Summarize(kDigits, std::vector<double>{kNaN}); }),
            "percentile must be in [0, 100], got nan");
  EXPECT_EQ(InputErrorOf([] { EstimateFailureProbability(0, 0); }),
            "failure probability needs at least one sample, got n = 0");
  EXPECT_EQ(InputErrorOf([] { EstimateFailureProbability(1, 10, 1.0); }), "confidence must be in (0, 1), got 1");
  EXPECT_EQ(InputErrorOf([] { EstimateFailureProbability(1, 10, 0.0); }), "confidence must be in (0, 1), got 0");
  EXPECT_EQ(InputErrorOf([] { EstimateFailureProbability(1, 10, kNaN); }), "confidence must be in (0, 1), got nan");
  EXPECT_THROW(EstimateFailureProbability(11, 10), std::invalid_argument);
}

// 95% Clopper-Pearson intervals. The 12-digit values come from an
// independent bisection on the binomial tails in 40-digit arithmetic
// (mpmath): lower solves P(X >= k | p) = 0.025, upper solves
// P(X <= k | p) = 0.025, equivalent to the beta-quantile form
// lower = B^-1(0.025; k, n - k + 1), upper = B^-1(0.975; k + 1, n - k);
// they agree with the published values (0/10: 0.3084971; 1/10: 0.002528579,
// 0.4450161; 5/10: 0.187086, 0.812914) checked last to 1e-6.
TEST(Statistics, ClopperPearsonPublishedValues) {
  struct Case {
    std::uint64_t k, n;
    double lower, upper;
  };
  const std::vector<Case> cases = {{0, 10, 0.0, 0.308497107819},
                                   {1, 10, 0.00252857854446, 0.445016117028},
                                   {5, 10, 0.187086028447, 0.812913971553},
                                   {10, 10, 0.691502892181, 1.0},
                                   {3, 1000, 0.00061909993165, 0.00874202323848}};
  for (const Case& c : cases) {
    const FailureProbability f = EstimateFailureProbability(c.k, c.n);
    EXPECT_EQ(f.estimate, static_cast<double>(c.k) / static_cast<double>(c.n));
    EXPECT_NEAR(f.lower, c.lower, 1e-11) << c.k << "/" << c.n;
    EXPECT_NEAR(f.upper, c.upper, 1e-11) << c.k << "/" << c.n;
    EXPECT_EQ(f.confidence, 0.95);
  }
  // The published values, to their 1e-6.
  EXPECT_NEAR(EstimateFailureProbability(0, 10).upper, 0.3084971, 1e-6);
  EXPECT_NEAR(EstimateFailureProbability(1, 10).lower, 0.002528579, 1e-6);
  EXPECT_NEAR(EstimateFailureProbability(1, 10).upper, 0.4450161, 1e-6);
  EXPECT_NEAR(EstimateFailureProbability(5, 10).lower, 0.187086, 1e-6);
  EXPECT_NEAR(EstimateFailureProbability(5, 10).upper, 0.812914, 1e-6);
}

// Closed forms at the ends: k = 0 gives [0, 1 - (alpha/2)^(1/n)], k = n
// gives [(alpha/2)^(1/n), 1]; and the interval of k is the mirror of the
// interval of n - k.
TEST(Statistics, ClopperPearsonClosedFormsAndSymmetry) {
  for (const double confidence : {0.95, 0.9, 0.99}) {
    const double half_alpha = (1 - confidence) / 2;
    for (std::uint64_t n = 1; n <= 50; ++n) {
      const double root = std::pow(half_alpha, 1.0 / static_cast<double>(n));
      const FailureProbability none = EstimateFailureProbability(0, n, confidence);
      const FailureProbability all = EstimateFailureProbability(n, n, confidence);
      EXPECT_EQ(none.lower, 0.0);
      EXPECT_NEAR(none.upper, 1 - root, 1e-12);
      EXPECT_NEAR(all.lower, root, 1e-12);
      EXPECT_EQ(all.upper, 1.0);
      for (std::uint64_t k = 0; k <= n; ++k) {
        const FailureProbability f = EstimateFailureProbability(k, n, confidence);
        const FailureProbability mirror = EstimateFailureProbability(n - k, n, confidence);
        EXPECT_NEAR(f.lower, 1 - mirror.upper, 1e-12);
        EXPECT_LE(f.lower, f.estimate);
        EXPECT_GE(f.upper, f.estimate);
      }
    }
  }
}

}  // namespace
}  // namespace lvlin
