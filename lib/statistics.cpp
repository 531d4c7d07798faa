#include "lib/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <boost/math/special_functions/beta.hpp>

#include "lib/errors.h"
#include "lib/format_number.h"

namespace lvlin {
namespace {

struct Indexed {
  double value;
  std::uint64_t sample;
};

// The non-NaN values with their sample indices; throws if none is left.
std::vector<Indexed> NonNanValues(std::span<const double> values, std::span<const std::uint64_t> samples) {
  if (!samples.empty() && samples.size() != values.size())
    throw std::invalid_argument("Summarize: " + std::to_string(samples.size()) + " sample indices for " +
                                std::to_string(values.size()) + " values");
  std::vector<Indexed> kept;
  kept.reserve(values.size());
  for (std::size_t j = 0; j < values.size(); ++j)
    if (!std::isnan(values[j])) kept.push_back({values[j], samples.empty() ? j : samples[j]});
  if (values.empty()) throw InputError("no values to summarize: the column is empty");
  if (kept.empty())
    throw InputError("no values to summarize: " + std::to_string(values.size()) + " of " +
                     std::to_string(values.size()) + " are NaN");
  return kept;
}

void RequirePercent(double percent) {
  if (percent >= 0 && percent <= 100) return;  // false for NaN
  throw InputError("percentile must be in [0, 100], got " + FormatNumber(percent));
}

// numpy's _lerp: a + g (b - a), or b - (1 - g)(b - a) for g >= 0.5; the
// limit where a neighbour is infinite (numpy would give inf - inf = NaN).
double Lerp(double a, double b, double g) {
  if (g == 0 || a == b || std::isinf(a)) return a;
  if (std::isinf(b)) return b;
  const double diff = b - a;
  return g >= 0.5 ? b - diff * (1.0 - g) : a + diff * g;
}

// Type-7 percentile of sorted, non-empty, NaN-free values.
double SortedPercentile(const std::vector<double>& sorted, double percent) {
  const double h = static_cast<double>(sorted.size() - 1) * (percent / 100.0);
  const double j = std::floor(h);
  const std::size_t below = static_cast<std::size_t>(j);
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  return Lerp(sorted[below], sorted[above], h - j);
}

std::vector<double> SortedPercentiles(std::vector<double> sorted, std::span<const double> percents) {
  for (const double p : percents) RequirePercent(p);
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> out;
  out.reserve(percents.size());
  for (const double p : percents) out.push_back(SortedPercentile(sorted, p));
  return out;
}

double Mean(const std::vector<Indexed>& kept) {
  double sum = 0.0;
  for (const Indexed& x : kept) sum += x.value;
  return sum / static_cast<double>(kept.size());
}

double SampleStdDev(const std::vector<Indexed>& kept, double mean) {
  if (kept.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  double sum_sq = 0.0;
  for (const Indexed& x : kept) sum_sq += (x.value - mean) * (x.value - mean);
  return std::sqrt(sum_sq / static_cast<double>(kept.size() - 1));
}

}  // namespace

std::vector<double> Percentiles(std::span<const double> values, std::span<const double> percents) {
  std::vector<double> finite;
  for (const Indexed& x : NonNanValues(values, {})) finite.push_back(x.value);
  return SortedPercentiles(std::move(finite), percents);
}

SummaryStatistics Summarize(std::span<const double> values, std::span<const double> percents,
                            std::span<const std::uint64_t> samples) {
  // 1. Keep the non-NaN values with their sample indices.
  const std::vector<Indexed> kept = NonNanValues(values, samples);
  SummaryStatistics s;
  s.count = kept.size();
  s.skipped_nan = values.size() - kept.size();
  // 2. Moments, two passes.
  s.mean = Mean(kept);
  s.std_dev = SampleStdDev(kept, s.mean);
  // 3. Extremes: min_element / max_element return the first occurrence.
  const auto less = [](const Indexed& a, const Indexed& b) { return a.value < b.value; };
  const auto lo = std::min_element(kept.begin(), kept.end(), less);
  const auto hi = std::max_element(kept.begin(), kept.end(), less);
  s.min = lo->value;
  s.min_sample = lo->sample;
  s.max = hi->value;
  s.max_sample = hi->sample;
  // 4. Percentiles of the sorted values.
  std::vector<double> sorted;
  sorted.reserve(kept.size());
  for (const Indexed& x : kept) sorted.push_back(x.value);
  s.percentiles = SortedPercentiles(std::move(sorted), percents);
  return s;
}

FailureProbability EstimateFailureProbability(std::uint64_t failures, std::uint64_t samples,
                                              double confidence) {
  // 1. Arguments.
  if (samples == 0) throw InputError("failure probability needs at least one sample, got n = 0");
  if (!(confidence > 0 && confidence < 1))
    throw InputError("confidence must be in (0, 1), got " + FormatNumber(confidence));
  if (failures > samples)
    throw std::invalid_argument("failure probability: " + std::to_string(failures) + " failures in " +
                                std::to_string(samples) + " samples");
  // 2. Beta quantiles: the tail probability alpha/2 on each side.
  const double k = static_cast<double>(failures);
  const double n = static_cast<double>(samples);
  const double half_alpha = (1.0 - confidence) / 2.0;
  FailureProbability f{failures, samples, k / n, 0.0, 1.0, confidence};
  if (failures > 0) f.lower = boost::math::ibeta_inv(k, n - k + 1, half_alpha);
  if (failures < samples) f.upper = boost::math::ibetac_inv(k + 1, n - k, half_alpha);
  return f;
}

}  // namespace lvlin
