#include "lib/distributions.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <stdexcept>

#include <boost/math/distributions/normal.hpp>

#include "lib/format_number.h"
#include "lib/random_stream.h"

namespace lvlin {
namespace {

// Double precision throughout: no promotion to long double, whose width
// differs between platforms (80-bit x86, 128-bit aarch64, 64-bit MSVC).
using DoublePolicy = boost::math::policies::policy<boost::math::policies::promote_double<false>>;
using StandardNormal = boost::math::normal_distribution<double, DoublePolicy>;

constexpr int kFeistelRounds = 6;
constexpr double kLargestBelowOne = 1.0 - 0x1p-53;

std::string FiniteProblem(const char* name, double value) {
  if (std::isfinite(value)) return {};
  return std::string(name) + " must be finite, got " + FormatNumber(value);
}

std::string RangeProblem(double min, double max) {
  if (min <= max) return {};
  return "min must be <= max, got min " + FormatNumber(min) + " and max " + FormatNumber(max);
}

std::string CountProblem(std::int64_t count) {
  if (count >= 1) return {};
  return "count must be >= 1, got " + std::to_string(count);
}

std::string FirstProblem(std::initializer_list<std::string> problems) {
  for (const std::string& p : problems)
    if (!p.empty()) return p;
  return {};
}

std::string TruncationProblem(const Gaussian& g) {
  if (g.lo < g.hi && g.lo <= g.mean && g.mean <= g.hi) return {};  // no formatting on Draw's path
  if (std::isnan(g.lo)) return "lo must not be NaN";
  if (std::isnan(g.hi)) return "hi must not be NaN";
  const std::string interval = "truncation interval [" + FormatNumber(g.lo) + ", " + FormatNumber(g.hi) + "]";
  if (!(g.lo < g.hi)) return interval + " is empty: lo must be < hi";
  if (std::isnan(g.mean)) return {};  // reported as "mean must be finite"
  return interval + " excludes the mean " + FormatNumber(g.mean);
}

void RequireSampleInRange(std::uint64_t sample, std::uint64_t sample_count) {
  if (sample < sample_count) return;
  throw std::invalid_argument("sample index " + std::to_string(sample) + " is outside a campaign of " +
                              std::to_string(sample_count) + " samples");
}

// Smallest h >= 1 with 4^h >= n, i.e. 2h bits hold every value below n.
int FeistelHalfBits(std::uint64_t n) {
  int h = 1;
  while (h < 32 && ((n - 1) >> (2 * h)) != 0) ++h;
  return h;
}

// One pass of the balanced Feistel network on 2h bits: a bijection of
// [0, 4^h) for any round keys; round r maps (L, R) -> (R, L ^ f(R)).
std::uint64_t FeistelPass(std::uint64_t x, int h, const std::array<std::uint64_t, kFeistelRounds>& keys) {
  const std::uint64_t mask = h == 32 ? ~std::uint64_t{0} : (std::uint64_t{1} << h) - 1;
  std::uint64_t left = (x >> h) & mask;
  std::uint64_t right = x & mask;
  for (const std::uint64_t key : keys) {
    const std::uint64_t mixed = left ^ (SplitMix64Mix(right ^ key) & mask);
    left = right;
    right = mixed;
  }
  return (left << h) | right;
}

}  // namespace

std::string Uniform::Validate() const {
  return FirstProblem({FiniteProblem("min", min), FiniteProblem("max", max), RangeProblem(min, max)});
}

std::string Gaussian::Validate() const {
  const std::string sigma_sign = sigma >= 0 ? std::string() : "sigma must be >= 0, got " + FormatNumber(sigma);
  return FirstProblem(
      {FiniteProblem("mean", mean), FiniteProblem("sigma", sigma), sigma_sign, TruncationProblem(*this)});
}

std::string LinearGrid::Validate() const {
  return FirstProblem(
      {FiniteProblem("min", min), FiniteProblem("max", max), RangeProblem(min, max), CountProblem(count)});
}

std::string CircleGrid::Validate() const {
  const std::string sign = radius >= 0 ? std::string() : "radius must be >= 0, got " + FormatNumber(radius);
  return FirstProblem({FiniteProblem("radius", radius), sign, CountProblem(count)});
}

std::string Validate(const Distribution& distribution) {
  return std::visit([](const auto& kind) { return kind.Validate(); }, distribution);
}

void RequireValid(const Distribution& distribution, const InputLocation& where) {
  const std::string problem = Validate(distribution);
  if (!problem.empty()) throw InputError(where, problem);
}

double UniformQuantile(const Uniform& uniform, double u) {
  return std::clamp(uniform.min + u * (uniform.max - uniform.min), uniform.min, uniform.max);
}

double GaussianQuantile(const Gaussian& g, double u) {
  if (g.sigma == 0) return g.mean;
  // 1. Probability below lo and above hi (exactly 0 for an infinite bound).
  const StandardNormal phi;
  const double below = std::isinf(g.lo) ? 0.0 : cdf(phi, (g.lo - g.mean) / g.sigma);
  const double above = std::isinf(g.hi) ? 0.0 : cdf(complement(phi, (g.hi - g.mean) / g.sigma));
  const double mass = 1.0 - below - above;  // >= 0: lo <= mean <= hi
  // 2. Invert on the side of the median that keeps precision.
  const double p = below + u * mass;
  const double z = p <= 0.5 ? quantile(phi, p) : -quantile(phi, above + (1.0 - u) * mass);
  // 3. Back to the parameter's scale; round-off must not leave [lo, hi].
  return std::clamp(g.mean + g.sigma * z, g.lo, g.hi);
}

std::uint64_t LatinStratum(std::uint64_t seed, std::uint64_t dimension, std::uint64_t sample,
                           std::uint64_t sample_count) {
  RequireSampleInRange(sample, sample_count);
  if (sample_count == 1) return 0;
  // 1. Round keys: campaign-wide for this parameter.
  RandomStream stream = PermutationStream(seed, dimension);
  std::array<std::uint64_t, kFeistelRounds> keys;
  for (std::uint64_t& key : keys) key = stream();
  // 2. Cycle walking: re-encrypt until the value lands in [0, N). It ends,
  //    since the network's cycle through `sample` returns to sample < N.
  const int h = FeistelHalfBits(sample_count);
  std::uint64_t x = sample;
  do {
    x = FeistelPass(x, h, keys);
  } while (x >= sample_count);
  return x;
}

double UnitDraw(Sampling sampling, std::uint64_t seed, std::uint64_t sample, std::uint64_t dimension,
                std::uint64_t sample_count) {
  RequireSampleInRange(sample, sample_count);
  RandomStream stream = StreamFor(seed, sample, dimension);
  const double u = Uniform01(stream);
  if (sampling == Sampling::kIndependent) return u;
  const double stratum = static_cast<double>(LatinStratum(seed, dimension, sample, sample_count));
  // (stratum + u) / N can round up to 1 in the last stratum; stay inside (0, 1).
  return std::min((stratum + u) / static_cast<double>(sample_count), kLargestBelowOne);
}

double GridPoint(const LinearGrid& grid, std::uint64_t sample) {
  if (grid.count == 1) return grid.min;
  const std::uint64_t k = sample % static_cast<std::uint64_t>(grid.count);
  const double t = static_cast<double>(k) / static_cast<double>(grid.count - 1);
  return std::clamp((1.0 - t) * grid.min + t * grid.max, grid.min, grid.max);
}

double GridPoint(const CircleGrid& grid, std::uint64_t sample) {
  const std::uint64_t k = sample % static_cast<std::uint64_t>(grid.count);
  const double theta = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(grid.count);
  return grid.radius * (grid.axis == CircleGrid::Axis::kCosine ? std::cos(theta) : std::sin(theta));
}

double Draw(const Distribution& distribution, std::uint64_t seed, std::uint64_t sample,
            std::uint64_t dimension, std::uint64_t sample_count) {
  RequireValid(distribution);
  RequireSampleInRange(sample, sample_count);
  struct Visitor {
    std::uint64_t seed, sample, dimension, sample_count;
    double operator()(const Uniform& d) const {
      return UniformQuantile(d, UnitDraw(d.sampling, seed, sample, dimension, sample_count));
    }
    double operator()(const Gaussian& d) const {
      return GaussianQuantile(d, UnitDraw(d.sampling, seed, sample, dimension, sample_count));
    }
    double operator()(const LinearGrid& d) const { return GridPoint(d, sample); }
    double operator()(const CircleGrid& d) const { return GridPoint(d, sample); }
  };
  return std::visit(Visitor{seed, sample, dimension, sample_count}, distribution);
}

}  // namespace lvlin
