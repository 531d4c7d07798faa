#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>
#include <vector>

#include "lib/distributions.h"
#include "lib/errors.h"
#include "tests/utilities/input_error.h"
#include "tests/utilities/non_finite.h"

namespace lvlin {
namespace {

using testing::kInf;
using testing::kNaN;
constexpr std::uint64_t kDraws = 200000;

// Standard normal density and CDF from the C library (independent of the
// Boost code under test).
double phi(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi); }
double Phi(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

struct Moments {
  double mean = 0;
  double variance = 0;  // (n - 1) denominator
};

// Draws samples 0 .. n-1 of parameter `dimension` of an n-sample campaign.
std::vector<double> DrawAll(const Distribution& d, std::uint64_t n, std::uint64_t seed = 11,
                            std::uint64_t dimension = 0) {
  std::vector<double> x;
  x.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) x.push_back(Draw(d, seed, i, dimension, n));
  return x;
}

Moments MomentsOf(const std::vector<double>& x) {
  Moments m;
  for (const double v : x) m.mean += v;
  m.mean /= static_cast<double>(x.size());
  for (const double v : x) m.variance += (v - m.mean) * (v - m.mean);
  m.variance /= static_cast<double>(x.size() - 1);
  return m;
}

// ---- Validation: every message, exactly --------------------------------

TEST(Distributions, UniformMessages) {
  EXPECT_EQ(Validate(Uniform{.min = -1, .max = 2}), "");
  EXPECT_EQ(Validate(Uniform{.min = 1, .max = 1}), "");
  EXPECT_EQ(Validate(Uniform{.min = kNaN, .max = 1}), "min must be finite, got nan");
  EXPECT_EQ(Validate(Uniform{.min = 0, .max = kInf}), "max must be finite, got inf");
  EXPECT_EQ(Validate(Uniform{.min = 2, .max = 1}), "min must be <= max, got min 2 and max 1");
}

TEST(Distributions, GaussianMessages) {
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = 0}), "");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = 1, .lo = 0}), "");  // half-normal
  EXPECT_EQ(Validate(Gaussian{.mean = kNaN}), "mean must be finite, got nan");
  EXPECT_EQ(Validate(Gaussian{.mean = -kInf}), "mean must be finite, got -inf");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = kInf}), "sigma must be finite, got inf");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = -1}), "sigma must be >= 0, got -1");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = -0.002}), "sigma must be >= 0, got -0.002");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = 1, .lo = kNaN}), "lo must not be NaN");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = 1, .hi = kNaN}), "hi must not be NaN");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = 1, .lo = 2, .hi = 1}),
            "truncation interval [2, 1] is empty: lo must be < hi");
  EXPECT_EQ(Validate(Gaussian{.mean = 1, .sigma = 1, .lo = 1, .hi = 1}),
            "truncation interval [1, 1] is empty: lo must be < hi");
  EXPECT_EQ(Validate(Gaussian{.mean = 0, .sigma = 1, .lo = 1, .hi = 2}),
            "truncation interval [1, 2] excludes the mean 0");
  EXPECT_EQ(Validate(Gaussian{.mean = 3, .sigma = 1, .lo = -kInf, .hi = 2.5}),
            "truncation interval [-inf, 2.5] excludes the mean 3");
}

TEST(Distributions, GridMessages) {
  EXPECT_EQ(Validate(LinearGrid{.min = 0, .max = 1, .count = 1}), "");
  EXPECT_EQ(Validate(LinearGrid{.min = 0, .max = kNaN, .count = 3}), "max must be finite, got nan");
  EXPECT_EQ(Validate(LinearGrid{.min = 1, .max = 0, .count = 3}), "min must be <= max, got min 1 and max 0");
  EXPECT_EQ(Validate(LinearGrid{.min = 0, .max = 1, .count = 0}), "count must be >= 1, got 0");
  EXPECT_EQ(Validate(LinearGrid{.min = 0, .max = 1, .count = -3}), "count must be >= 1, got -3");
  EXPECT_EQ(Validate(CircleGrid{.radius = 1e-3, .count = 8}), "");
  EXPECT_EQ(Validate(CircleGrid{.radius = kInf, .count = 8}), "radius must be finite, got inf");
  EXPECT_EQ(Validate(CircleGrid{.radius = -1, .count = 8}), "radius must be >= 0, got -1");
  EXPECT_EQ(Validate(CircleGrid{.radius = 1, .count = 0}), "count must be >= 1, got 0");
}

TEST(Distributions, RequireValidAndDrawThrow) {
  const Distribution bad = Gaussian{.mean = 0, .sigma = -1};
  const std::optional<InputError> e = testing::CaughtInputError(
      [&] { RequireValid(bad, InputLocation{"cases/mc.toml", 12, "dispersions.misalignment"}); });
  ASSERT_TRUE(e) << "no InputError";
  EXPECT_STREQ(e->what(), "cases/mc.toml:12: dispersions.misalignment: sigma must be >= 0, got -1");
  EXPECT_EQ(e->problem(), "sigma must be >= 0, got -1");
  EXPECT_NO_THROW(RequireValid(Uniform{}));
  EXPECT_THROW(Draw(bad, 1, 0, 0, 10), InputError);
  EXPECT_EQ(testing::InvalidArgumentOf([] { Draw(Uniform{}, 1, 10, 0, 10); }),
            "sample index 10 is outside a campaign of 10 samples");
  EXPECT_THROW(LatinStratum(1, 0, 0, 0), std::invalid_argument);
}

// ---- Reproducibility ---------------------------------------------------

// u = 0x1.02fb43e386626p-2 is the first Uniform01 of StreamFor(42, 7, 3)
// (pinned in test_random_stream); -1 + 4 u is exact IEEE arithmetic.
TEST(Distributions, DrawsPinned) {
  EXPECT_EQ(Draw(Uniform{.min = -1, .max = 3}, 42, 7, 3, 10), 0x1.7da1f1c3313p-7);
  // 1 + 2 Phi^-1(u); Boost's quantile goes through std::log / std::exp,
  // so this one is pinned to round-off, not to the bit.
  EXPECT_NEAR(Draw(Gaussian{.mean = 1, .sigma = 2}, 42, 7, 3, 10), -0.33071065271711886, 1e-15);
}

// Campaign A disperses (mass, misalignment) as dimensions 0 and 1, drawn
// column by column; campaign B appends the centre of gravity as dimension 2
// and draws row by row. A's columns come out unchanged.
TEST(Distributions, AddingAParameterKeepsTheOthers) {
  constexpr std::uint64_t kN = 50;
  const Distribution mass = Gaussian{.mean = 5e5, .sigma = 5e3};  // kg
  const Distribution misalignment =
      Uniform{.min = -2e-3, .max = 2e-3, .sampling = Sampling::kLatinHypercube};  // rad
  const Distribution cg = Gaussian{.mean = 20, .sigma = 0.1, .sampling = Sampling::kLatinHypercube};  // m
  const std::vector<double> mass_a = DrawAll(mass, kN, 3, 0), misalignment_a = DrawAll(misalignment, kN, 3, 1);
  for (std::uint64_t i = 0; i < kN; ++i) {
    const std::vector<double> row_b = {Draw(mass, 3, i, 0, kN), Draw(misalignment, 3, i, 1, kN),
                                       Draw(cg, 3, i, 2, kN)};
    EXPECT_EQ(row_b[0], mass_a[i]);
    EXPECT_EQ(row_b[1], misalignment_a[i]);
  }
}

// ---- Moments ------------------------------------------------------------

TEST(Distributions, UniformMoments) {
  const double a = -1, b = 3, n = kDraws;
  const Moments m = MomentsOf(DrawAll(Uniform{.min = a, .max = b}, kDraws));
  const double var = (b - a) * (b - a) / 12, mu4 = std::pow(b - a, 4) / 80;
  EXPECT_NEAR(m.mean, (a + b) / 2, 4 * std::sqrt(var / n));
  EXPECT_NEAR(m.variance, var, 4 * std::sqrt((mu4 - var * var) / n));
}

TEST(Distributions, GaussianMoments) {
  const double mu = 1, sigma = 2, n = kDraws;
  const std::vector<double> x = DrawAll(Gaussian{.mean = mu, .sigma = sigma}, kDraws);
  const Moments m = MomentsOf(x);
  EXPECT_NEAR(m.mean, mu, 4 * sigma / std::sqrt(n));
  EXPECT_NEAR(m.variance, sigma * sigma, 4 * sigma * sigma * std::sqrt(2 / n));
  // Shape: the fraction beyond 2 sigma is 2 Phi(-2) = 0.0455.
  const double p = 2 * Phi(-2);
  const double beyond = static_cast<double>(
      std::count_if(x.begin(), x.end(), [&](double v) { return std::abs(v - mu) > 2 * sigma; }));
  EXPECT_NEAR(beyond / n, p, 4 * std::sqrt(p * (1 - p) / n));
}

TEST(Distributions, SigmaZeroGivesTheMean) {
  EXPECT_EQ(Draw(Gaussian{.mean = 7.5, .sigma = 0}, 1, 3, 0, 10), 7.5);
  EXPECT_EQ(Draw(Gaussian{.mean = 7.5, .sigma = 0, .sampling = Sampling::kLatinHypercube}, 1, 3, 0, 10), 7.5);
}

// Closed form of N(mu, sigma^2) truncated to [mu + a sigma, mu + b sigma]:
//   mean = mu + sigma (phi(a) - phi(b)) / Z,  Z = Phi(b) - Phi(a)
//   var  = sigma^2 [1 + (a phi(a) - b phi(b)) / Z - ((phi(a) - phi(b)) / Z)^2]
void ExpectTruncatedMoments(const Gaussian& g) {
  const double a = (g.lo - g.mean) / g.sigma, b = (g.hi - g.mean) / g.sigma;
  const double pa = std::isinf(a) ? 0.0 : phi(a), pb = std::isinf(b) ? 0.0 : phi(b);
  const double z = Phi(b) - Phi(a);
  const double mean = g.mean + g.sigma * (pa - pb) / z;
  const double a_pa = std::isinf(a) ? 0.0 : a * pa, b_pb = std::isinf(b) ? 0.0 : b * pb;
  const double var = g.sigma * g.sigma * (1 + (a_pa - b_pb) / z - std::pow((pa - pb) / z, 2));
  const std::vector<double> x = DrawAll(g, kDraws);
  EXPECT_GE(*std::min_element(x.begin(), x.end()), g.lo);
  EXPECT_LE(*std::max_element(x.begin(), x.end()), g.hi);
  EXPECT_NEAR(MomentsOf(x).mean, mean, 4 * std::sqrt(var / kDraws));
}

TEST(Distributions, TruncatedGaussianMean) {
  ExpectTruncatedMoments(Gaussian{.mean = 0.5, .sigma = 2, .lo = -1.5, .hi = 4.5});  // a = -1, b = 2
  ExpectTruncatedMoments(Gaussian{.mean = 1, .sigma = 0.5, .lo = 1});               // half-normal
  ExpectTruncatedMoments(Gaussian{.mean = 0, .sigma = 1, .lo = -0.1, .hi = 3});     // narrow side
}

TEST(Distributions, GaussianQuantileTails) {
  const Gaussian standard{.mean = 0, .sigma = 1};
  EXPECT_NEAR(GaussianQuantile(standard, 0.975), 1.959963984540054, 1e-14);  // Phi^-1(0.975)
  EXPECT_NEAR(GaussianQuantile(Gaussian{.mean = 3, .sigma = 1}, 0.5), 3.0, 1e-15);
  // The upper half goes through the exact complement 1 - u: symmetric to the bit.
  EXPECT_EQ(GaussianQuantile(standard, 1 - 0x1p-40), -GaussianQuantile(standard, 0x1p-40));
  // Phi^-1(2^-40) = -7.04770025666440873 (mpmath, 30 digits).
  EXPECT_NEAR(GaussianQuantile(standard, 0x1p-40), -7.04770025666440873, 1e-14);
  // Extreme u stay inside a truncation interval.
  const Gaussian narrow{.mean = 0, .sigma = 1, .lo = 0, .hi = 1e-10};
  for (const double u : {0x1p-53, 0.5, 1 - 0x1p-53}) {
    EXPECT_GE(GaussianQuantile(narrow, u), 0.0);
    EXPECT_LE(GaussianQuantile(narrow, u), 1e-10);
  }
}

// ---- Latin hypercube ----------------------------------------------------

TEST(Distributions, LatinStratumIsAPermutation) {
  std::vector<std::uint64_t> sizes;
  for (std::uint64_t n = 1; n <= 300; ++n) sizes.push_back(n);
  for (const std::uint64_t n : {1000u, 4096u, 4097u, 65537u}) sizes.push_back(n);
  for (const std::uint64_t n : sizes) {
    std::vector<char> hit(n, 0);
    for (std::uint64_t i = 0; i < n; ++i) hit[LatinStratum(9, 2, i, n)] += 1;
    ASSERT_EQ(std::count(hit.begin(), hit.end(), 1), static_cast<std::ptrdiff_t>(n)) << "N = " << n;
  }
}

TEST(Distributions, LatinOneSamplePerStratum) {
  constexpr std::uint64_t kN = 1000;
  const Uniform unit{.min = 0, .max = 1, .sampling = Sampling::kLatinHypercube};
  std::set<std::uint64_t> strata;
  for (const double x : DrawAll(unit, kN)) strata.insert(static_cast<std::uint64_t>(std::floor(x * kN)));
  EXPECT_EQ(strata.size(), kN);
  EXPECT_EQ(*strata.rbegin(), kN - 1);
  // Gaussian: u of sample i lies in its stratum, and the value is F^-1(u).
  const Gaussian g{.mean = 0, .sigma = 1, .lo = -2, .hi = 3, .sampling = Sampling::kLatinHypercube};
  for (std::uint64_t i = 0; i < kN; ++i) {
    const double k = static_cast<double>(LatinStratum(11, 0, i, kN));
    const double u = UnitDraw(Sampling::kLatinHypercube, 11, i, 0, kN);
    ASSERT_GE(u, k / kN);
    ASSERT_LE(u, (k + 1) / kN);
    ASSERT_EQ(Draw(g, 11, i, 0, kN), GaussianQuantile(g, u));
  }
}

// The stratum of a fixed sample, over campaigns (seeds), is uniform on the
// N strata: each count within 4 binomial standard errors of seeds / N.
TEST(Distributions, LatinStratumMarginalIsUniform) {
  constexpr std::uint64_t kN = 5, kSeeds = 50000;
  for (const std::uint64_t sample : {0u, 3u}) {
    std::vector<double> count(kN, 0);
    for (std::uint64_t seed = 0; seed < kSeeds; ++seed) count[LatinStratum(seed, 0, sample, kN)] += 1;
    const double p = 1.0 / kN, se = std::sqrt(kSeeds * p * (1 - p));
    for (const double c : count) EXPECT_NEAR(c, kSeeds * p, 4 * se);
  }
}

// Two parameters get unrelated permutations: strata uncorrelated.
TEST(Distributions, LatinDimensionsIndependent) {
  constexpr std::uint64_t kN = 10000;
  double sxy = 0, sxx = 0;
  const double mid = (kN - 1) / 2.0;
  for (std::uint64_t i = 0; i < kN; ++i) {
    const double x = static_cast<double>(LatinStratum(4, 0, i, kN)) - mid;
    const double y = static_cast<double>(LatinStratum(4, 1, i, kN)) - mid;
    sxy += x * y;
    sxx += x * x;  // the same for y: both are permutations of 0 .. N-1
  }
  EXPECT_LT(std::abs(sxy / sxx), 4 / std::sqrt(static_cast<double>(kN)));
}

// LHS removes almost all of the sampling error of a mean: the LHS mean of
// 10000 Gaussian draws is within 5% of the independent-sampling standard
// error (its own error is about 0.4% of it).
TEST(Distributions, LatinGaussianMeanIsTight) {
  constexpr std::uint64_t kN = 10000;
  const Gaussian g{.mean = 2, .sigma = 3, .sampling = Sampling::kLatinHypercube};
  const Moments m = MomentsOf(DrawAll(g, kN));
  EXPECT_NEAR(m.mean, 2.0, 0.05 * 3 / std::sqrt(static_cast<double>(kN)));
  EXPECT_NEAR(m.variance, 9.0, 4 * 9 * std::sqrt(2.0 / kN));
}

// ---- Grids --------------------------------------------------------------

TEST(Distributions, LinearGridPoints) {
  const Distribution grid = LinearGrid{.min = 0, .max = 1, .count = 5};
  const std::vector<double> expected = {0, 0.25, 0.5, 0.75, 1, 0, 0.25};  // repeats after 5
  for (std::uint64_t i = 0; i < expected.size(); ++i) EXPECT_EQ(Draw(grid, 1, i, 0, 7), expected[i]);
  EXPECT_EQ(Draw(LinearGrid{.min = -0.3, .max = 0.7, .count = 3}, 1, 2, 0, 3), 0.7);  // end exact
  EXPECT_EQ(Draw(LinearGrid{.min = 2, .max = 9, .count = 1}, 1, 4, 0, 10), 2.0);
}

// A thrust-misalignment circle: pitch = r cos(2 pi k / 8), yaw = r sin(...).
TEST(Distributions, CircleGridPoints) {
  const double r = 2e-3;  // rad
  const Distribution pitch = CircleGrid{.radius = r, .count = 8, .axis = CircleGrid::Axis::kCosine};
  const Distribution yaw = CircleGrid{.radius = r, .count = 8, .axis = CircleGrid::Axis::kSine};
  EXPECT_EQ(Draw(pitch, 1, 0, 0, 16), r);
  EXPECT_EQ(Draw(yaw, 1, 0, 1, 16), 0.0);
  EXPECT_NEAR(Draw(pitch, 1, 1, 0, 16), r / std::numbers::sqrt2, 1e-18);
  EXPECT_NEAR(Draw(yaw, 1, 1, 1, 16), r / std::numbers::sqrt2, 1e-18);
  EXPECT_NEAR(Draw(pitch, 1, 2, 0, 16), 0.0, 1e-18);
  EXPECT_EQ(Draw(yaw, 1, 2, 1, 16), r);
  EXPECT_NEAR(Draw(pitch, 1, 4, 0, 16), -r, 1e-18);
  EXPECT_NEAR(Draw(yaw, 1, 6, 1, 16), -r, 1e-18);
  for (std::uint64_t i = 0; i < 16; ++i) {
    const double p = Draw(pitch, 1, i, 0, 16), y = Draw(yaw, 1, i, 1, 16);
    EXPECT_NEAR(std::hypot(p, y), r, 1e-18);
    EXPECT_EQ(p, Draw(pitch, 1, i % 8, 0, 16));  // the sweep repeats after count
  }
}

}  // namespace
}  // namespace lvlin
