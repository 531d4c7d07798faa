#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <vector>

#include "lib/random_stream.h"

namespace lvlin {
namespace {

std::vector<std::uint64_t> FirstBits(RandomStream stream, int n) {
  std::vector<std::uint64_t> out;
  for (int i = 0; i < n; ++i) out.push_back(stream());
  return out;
}

// Sample correlation of two equally long columns.
double Correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / n;
    my += y[i] / n;
  }
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

// Published output of the reference code splitmix64.c seeded with 0.
TEST(RandomStream, SplitMix64MatchesReference) {
  std::uint64_t state = 0;
  EXPECT_EQ(SplitMix64Next(state), 0xe220a8397b1dcdafu);
  EXPECT_EQ(SplitMix64Next(state), 0x6e789e6aa1b965f4u);
  EXPECT_EQ(SplitMix64Next(state), 0x06c45d188009454fu);
}

// Output of the reference xoshiro256starstar.c from the state {1, 2, 3, 4}
// (the test vector of the rand_xoshiro crate).
TEST(RandomStream, Xoshiro256StarStarMatchesReference) {
  RandomStream stream(std::array<std::uint64_t, 4>{1, 2, 3, 4});
  const std::vector<std::uint64_t> expected = {11520u,
                                               0u,
                                               1509978240u,
                                               1215971899390074240u,
                                               1216172134540287360u,
                                               607988272756665600u,
                                               16172922978634559625u,
                                               8476171486693032832u,
                                               10595114339597558777u,
                                               2904607092377533576u};
  EXPECT_EQ(FirstBits(stream, 10), expected);
  EXPECT_THROW(RandomStream(std::array<std::uint64_t, 4>{}), std::invalid_argument);
}

TEST(RandomStream, SameKeySameBits) {
  EXPECT_EQ(FirstBits(SampleStream(7, 123), 100), FirstBits(SampleStream(7, 123), 100));
  EXPECT_EQ(FirstBits(StreamFor(7, 123, 4), 100), FirstBits(StreamFor(7, 123, 4), 100));
  EXPECT_EQ(FirstBits(PermutationStream(7, 4), 100), FirstBits(PermutationStream(7, 4), 100));
}

TEST(RandomStream, DifferentKeysDifferentStreams) {
  std::set<std::uint64_t> by_sample, by_dimension, by_seed;
  for (std::uint64_t i = 0; i < 10000; ++i) {
    by_sample.insert(SampleStream(1, i)());
    by_dimension.insert(StreamFor(1, 0, i)());
    by_seed.insert(SampleStream(i, 0)());
  }
  EXPECT_EQ(by_sample.size(), 10000u);
  EXPECT_EQ(by_dimension.size(), 10000u);
  EXPECT_EQ(by_seed.size(), 10000u);
  // The three families and swapped indices never share a stream.
  EXPECT_NE(SampleStream(1, 3)(), StreamFor(1, 3, 0)());
  EXPECT_NE(StreamFor(1, 3, 5)(), StreamFor(1, 5, 3)());
  EXPECT_NE(PermutationStream(1, 3)(), SampleStream(1, 3)());
  EXPECT_NE(SampleStream(1, 2)(), SampleStream(2, 1)());
}

// Regression: the campaign values of every saved study depend on these.
TEST(RandomStream, FirstValuesPinned) {
  EXPECT_EQ(FirstBits(SampleStream(42, 0), 4),
            (std::vector<std::uint64_t>{0xa0e8fc50604e6df7u, 0xe202b23f38923af1u, 0x397e37965e2f4284u,
                                        0x60240431223a894fu}));
  RandomStream stream = StreamFor(42, 7, 3);
  EXPECT_EQ(Uniform01(stream), 0x1.02fb43e386626p-2);
  EXPECT_EQ(Uniform01(stream), 0x1.698ba43b029b8p-1);
  EXPECT_EQ(Uniform01(stream), 0x1.37c2c6bf9ecd4p-1);
  EXPECT_EQ(Uniform01(stream), 0x1.51620263de556p-1);
}

// The state {1, 0, 0, 0} first yields 0 (k = 0 is redrawn), then
// rotl(5, 7) * 9 = 5760, whose top 53 bits are k = 5760 >> 11 = 2.
TEST(RandomStream, Uniform01RedrawsZero) {
  RandomStream stream(std::array<std::uint64_t, 4>{1, 0, 0, 0});
  EXPECT_EQ(Uniform01(stream), 0x1p-52);
}

TEST(RandomStream, Uniform01IsUniformOnOpenInterval) {
  constexpr int kN = 1000000;
  RandomStream stream = SampleStream(2024, 0);
  double sum = 0, sum_sq = 0;
  for (int i = 0; i < kN; ++i) {
    const double u = Uniform01(stream);
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_EQ(std::ldexp(u, 53), std::floor(std::ldexp(u, 53)));  // a multiple of 2^-53
    sum += u;
    sum_sq += (u - 0.5) * (u - 0.5);
  }
  // Mean 1/2 (variance 1/12); variance 1/12 (fourth central moment 1/80).
  EXPECT_NEAR(sum / kN, 0.5, 4 * std::sqrt(1.0 / 12 / kN));
  EXPECT_NEAR(sum_sq / kN, 1.0 / 12, 4 * std::sqrt((1.0 / 80 - 1.0 / 144) / kN));
}

// Neighbouring samples, and two parameters of one sample, are uncorrelated:
// |r| below 4 standard errors (1/sqrt(n) for independent columns).
TEST(RandomStream, NeighbouringStreamsUncorrelated) {
  constexpr int kN = 100000;
  std::vector<double> sample_i, sample_next, dimension_0, dimension_1;
  for (std::uint64_t i = 0; i < kN; ++i) {
    RandomStream a = SampleStream(5, i), b = SampleStream(5, i + 1);
    RandomStream c = StreamFor(5, i, 0), d = StreamFor(5, i, 1);
    sample_i.push_back(Uniform01(a));
    sample_next.push_back(Uniform01(b));
    dimension_0.push_back(Uniform01(c));
    dimension_1.push_back(Uniform01(d));
  }
  const double bound = 4 / std::sqrt(static_cast<double>(kN));
  EXPECT_LT(std::abs(Correlation(sample_i, sample_next)), bound);
  EXPECT_LT(std::abs(Correlation(dimension_0, dimension_1)), bound);
  EXPECT_LT(std::abs(Correlation(sample_i, dimension_0)), bound);
}

}  // namespace
}  // namespace lvlin
