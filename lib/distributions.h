#pragma once
// Distributions of the dispersed parameters of a Monte Carlo campaign, and of
// the deterministic sweeps that share its machinery.
//
//   Uniform     U(min, max)                          random or Latin hypercube
//   Gaussian    N(mean, sigma^2), optionally truncated to [lo, hi]
//                                                     random or Latin hypercube
//   LinearGrid  count points from min to max          deterministic sweep
//   CircleGrid  count points on a circle of radius r  deterministic sweep of two
//               parameters: the cosine one (pitch = r cos theta_k) and the
//               sine one (yaw = r sin theta_k), theta_k = 2 pi k / count
//
// Values carry the SI unit of the parameter they disperse (a thrust
// misalignment in rad, a mass in kg); the distribution itself is unit-free.
//
// Draw(distribution, seed, sample, dimension, sample_count) is a pure
// function of its arguments: a sample's value of parameter `dimension` comes
// from StreamFor(seed, sample, dimension) (lib/random_stream.h), so it does
// not depend on threads, shards, or on which other parameters exist.
//
// Random kinds are sampled by inversion, x = F^-1(u), u in (0, 1):
//   independent       u = Uniform01(StreamFor(seed, sample, dimension))
//   Latin hypercube   u = (perm(sample) + Uniform01(same stream)) / N, where
//                     perm is a permutation of [0, N) fixed by (seed,
//                     dimension): sample i lies in stratum perm(i) of N
//                     equiprobable strata, exactly one sample per stratum
//                     (McKay, Beckman, Conover 1979, Technometrics 21(2)).
// The Gaussian inverse CDF is Boost.Math's (double precision throughout, no
// long-double promotion, so results do not depend on the platform's long
// double); it relies on std::log/std::exp, hence the Gaussian values are
// reproducible to the last bit only on one C library.

#include <cstdint>
#include <limits>
#include <string>
#include <variant>

#include "lib/errors.h"

namespace lvlin {

/// How a random kind places its samples.
enum class Sampling {
  kIndependent,     ///< every sample draws u independently
  kLatinHypercube,  ///< one sample in each of the campaign's N strata
};

/// Uniform on [min, max]: F^-1(u) = min + u (max - min), clamped to
/// [min, max]. min == max gives min.
struct Uniform {
  double min = 0.0;
  double max = 1.0;
  Sampling sampling = Sampling::kIndependent;

  /// "" if valid, else the first problem, exactly one of
  ///   "min must be finite, got <min>"   "max must be finite, got <max>"
  ///   "min must be <= max, got min <min> and max <max>"
  std::string Validate() const;
};

/// Gaussian N(mean, sigma^2) truncated to [lo, hi] (the default bounds
/// -inf, +inf mean no truncation; one bound may stay infinite). With
/// a = (lo - mean)/sigma, b = (hi - mean)/sigma and Phi the standard normal
/// CDF, F^-1(u) = mean + sigma Phi^-1(Phi(a) + u (Phi(b) - Phi(a))), clamped
/// to [lo, hi]; the upper half is evaluated through the complement
/// (1 - Phi) so the upper tail keeps full precision. sigma = 0 gives mean.
struct Gaussian {
  double mean = 0.0;
  double sigma = 1.0;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  Sampling sampling = Sampling::kIndependent;

  /// "" if valid, else the first problem, exactly one of
  ///   "mean must be finite, got <mean>"   "sigma must be finite, got <sigma>"
  ///   "sigma must be >= 0, got <sigma>"
  ///   "lo must not be NaN"                "hi must not be NaN"
  ///   "truncation interval [<lo>, <hi>] is empty: lo must be < hi"
  ///   "truncation interval [<lo>, <hi>] excludes the mean <mean>"
  std::string Validate() const;
};

/// count points x_k = (1 - t) min + t max, t = k / (count - 1),
/// k = 0 .. count - 1 (both ends exact); count = 1 gives min. Sample i takes
/// point k = i mod count, so a campaign of count samples visits each point
/// once and a longer one repeats the sweep.
struct LinearGrid {
  double min = 0.0;
  double max = 1.0;
  std::int64_t count = 1;

  /// "" if valid, else the first problem, exactly one of
  ///   "min must be finite, got <min>"   "max must be finite, got <max>"
  ///   "min must be <= max, got min <min> and max <max>"
  ///   "count must be >= 1, got <count>"
  std::string Validate() const;
};

/// count points on a circle of radius r: theta_k = 2 pi k / count,
/// k = i mod count for sample i; the parameter takes r cos(theta_k)
/// (Axis::kCosine, e.g. pitch misalignment) or r sin(theta_k)
/// (Axis::kSine, e.g. yaw misalignment). Give both parameters of the pair
/// the same radius and count.
struct CircleGrid {
  enum class Axis { kCosine, kSine };
  double radius = 0.0;
  std::int64_t count = 1;
  Axis axis = Axis::kCosine;

  /// "" if valid, else the first problem, exactly one of
  ///   "radius must be finite, got <radius>"   "radius must be >= 0, got <radius>"
  ///   "count must be >= 1, got <count>"
  std::string Validate() const;
};

/// A dispersed or swept parameter. Numbers in messages use FormatNumber().
using Distribution = std::variant<Uniform, Gaussian, LinearGrid, CircleGrid>;

/// The kind's Validate() message: "" when the distribution is valid.
/// Does not throw.
std::string Validate(const Distribution& distribution);

/// Throws InputError(where, Validate(distribution)) if that is not empty;
/// `where` names the case key the caller read it from.
void RequireValid(const Distribution& distribution, const InputLocation& where = {});

/// The value of parameter `dimension` in sample `sample` of a campaign of
/// `sample_count` samples with `seed` (see the file comment). Throws
/// InputError if the distribution is invalid, std::invalid_argument if
/// sample >= sample_count.
double Draw(const Distribution& distribution, std::uint64_t seed, std::uint64_t sample,
            std::uint64_t dimension, std::uint64_t sample_count);

/// The inverse CDF F^-1(u) of a valid Uniform; u in (0, 1). Does not throw.
double UniformQuantile(const Uniform& uniform, double u);

/// The inverse CDF F^-1(u) of a valid (truncated) Gaussian; u in (0, 1).
/// Does not throw for a valid distribution and such u.
double GaussianQuantile(const Gaussian& gaussian, double u);

/// perm(sample): the Latin-hypercube stratum, in [0, sample_count), of
/// `sample` for parameter `dimension`. perm is a bijection of
/// [0, sample_count) fixed by (seed, dimension) and sample_count: a
/// 6-round balanced Feistel network on the smallest even bit width 2h with
/// 4^h >= sample_count, round keys drawn from PermutationStream(seed,
/// dimension), restricted to [0, sample_count) by cycle walking (Black &
/// Rogaway, "Ciphers with arbitrary finite domains", CT-RSA 2002). It costs
/// O(1) per sample (expected fewer than 4 network passes), where a stored
/// Fisher-Yates shuffle would cost O(N) per call or O(N) memory per
/// parameter. Throws std::invalid_argument if sample >= sample_count.
std::uint64_t LatinStratum(std::uint64_t seed, std::uint64_t dimension, std::uint64_t sample,
                           std::uint64_t sample_count);

/// The unit draw u in (0, 1) a random kind inverts (see the file comment).
/// Throws std::invalid_argument if sample >= sample_count.
double UnitDraw(Sampling sampling, std::uint64_t seed, std::uint64_t sample, std::uint64_t dimension,
                std::uint64_t sample_count);

/// The point of a valid grid taken by sample `sample`. Does not throw.
double GridPoint(const LinearGrid& grid, std::uint64_t sample);
double GridPoint(const CircleGrid& grid, std::uint64_t sample);

}  // namespace lvlin
