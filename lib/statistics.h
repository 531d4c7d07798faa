#pragma once
// Summary statistics of a Monte Carlo campaign's outcomes, and the failure
// probability with its exact confidence interval.
//
// An outcome column holds one value per sample that succeeded (a margin in
// dB, a peak angle in rad, ...). NaN entries are skipped and counted, so a
// caller may also pass NaN for the samples that failed; +-inf are kept (an
// unconditionally stable loop has an infinite gain margin), which makes the
// mean and the standard deviation infinite or NaN but leaves min, max and the
// percentiles meaningful. No I/O.

#include <cstdint>
#include <span>
#include <vector>

namespace lvlin {

/// Summary of the non-NaN values of an outcome column.
struct SummaryStatistics {
  std::uint64_t count = 0;        ///< n, the values used
  std::uint64_t skipped_nan = 0;  ///< NaN entries left out
  double mean = 0.0;              ///< sum x_i / n
  double std_dev = 0.0;           ///< sqrt(sum (x_i - mean)^2 / (n - 1)); NaN if n = 1
  double min = 0.0;               ///< smallest value
  std::uint64_t min_sample = 0;   ///< sample index of the first occurrence of min
  double max = 0.0;               ///< largest value
  std::uint64_t max_sample = 0;   ///< sample index of the first occurrence of max
  std::vector<double> percentiles;  ///< one per requested percent, see Percentiles()
};

/// Statistics of `values`. values[j] belongs to sample samples[j], or to
/// sample j when `samples` is empty. The mean and the deviations are summed
/// in two passes (no cancellation of a large mean). `percents` (each in
/// [0, 100]) are evaluated as by Percentiles(). Throws InputError if no value
/// is left after skipping NaN ("no values to summarize: the column is empty",
/// "no values to summarize: <n> of <n> are NaN") or a percent is outside
/// [0, 100]; std::invalid_argument if `samples` is
/// neither empty nor as long as `values`.
SummaryStatistics Summarize(std::span<const double> values, std::span<const double> percents = {},
                            std::span<const std::uint64_t> samples = {});

/// Percentiles of the non-NaN values by linear interpolation between order
/// statistics: the 'linear' method (Hyndman & Fan 1996 type 7, the default
/// of numpy.percentile, R's quantile and Excel's PERCENTILE.INC). With the
/// sorted values x_0 <= ... <= x_{n-1} and percent p:
///   h = (p / 100) (n - 1),  j = floor(h),  g = h - j,
///   P(p) = x_j + g (x_{j+1} - x_j),
/// evaluated as numpy's _lerp does (x_{j+1} - (1 - g)(x_{j+1} - x_j) when
/// g >= 0.5: the same floating-point operations as numpy); P(0) = min,
/// P(100) = max. Where g = 0 or x_j = x_{j+1} the result is x_j itself;
/// where a neighbour is infinite it is that infinity (x_j if both are), where
/// numpy would return NaN. Throws InputError if a percent is NaN or outside
///   [0, 100] ("percentile must be in [0, 100], got <p>") or no value is
///   left after skipping NaN.
std::vector<double> Percentiles(std::span<const double> values, std::span<const double> percents);

/// A failure probability estimate from k failures in n samples.
struct FailureProbability {
  std::uint64_t failures = 0;  ///< k
  std::uint64_t samples = 0;   ///< n
  double estimate = 0.0;       ///< k / n
  double lower = 0.0;          ///< lower end of the confidence interval
  double upper = 0.0;          ///< upper end of the confidence interval
  double confidence = 0.95;    ///< 1 - alpha
};

/// k / n with the exact two-sided Clopper-Pearson interval (Clopper &
/// Pearson 1934, Biometrika 26(4) 404-413) at level 1 - alpha:
///   lower = B^-1(alpha/2; k, n - k + 1)       (0 when k = 0)
///   upper = B^-1(1 - alpha/2; k + 1, n - k)   (1 when k = n)
/// with B^-1(q; a, b) the q-quantile of the Beta(a, b) distribution
/// (boost::math::ibeta_inv / ibetac_inv). The interval covers the true
/// probability with probability >= 1 - alpha for every true probability.
/// Throws InputError if n = 0 ("failure probability needs at least one
/// sample, got n = 0") or confidence is not in (0, 1) ("confidence must be
/// in (0, 1), got <c>"); std::invalid_argument if k > n.
FailureProbability EstimateFailureProbability(std::uint64_t failures, std::uint64_t samples,
                                              double confidence = 0.95);

}  // namespace lvlin
