#pragma once
// Reproducible random streams for Monte Carlo campaigns.
//
// Every random number of a campaign comes from a stream that is a pure
// function of integers the user can see:
//
//   SampleStream(seed, sample)            the stream of one sample
//   StreamFor(seed, sample, dimension)    one dispersed parameter of one sample
//   PermutationStream(seed, dimension)    campaign-wide draws of one parameter
//                                         (the Latin-hypercube permutation)
//
// Nothing depends on threads, processes, shards or the order in which streams
// are created, so sample 4711 of a campaign reproduces bit for bit when it is
// re-run alone, and adding a parameter (a new dimension) leaves the values of
// the others unchanged.
//
// Construction. The key words (a domain tag, the seed, the indices) are
// hashed with the SplitMix64 mixing function into a 64-bit key; a SplitMix64
// sequence started at that key fills the 256-bit state of a xoshiro256**
// generator, as the xoshiro authors recommend for seeding.
//   SplitMix64: G. L. Steele, D. Lea, C. H. Flood, "Fast splittable
//     pseudorandom number generators", OOPSLA 2014, doi:10.1145/2660193.2660195;
//     constants of the reference code https://prng.di.unimi.it/splitmix64.c
//     (Stafford's "Mix13" finaliser, as in java.util.SplittableRandom).
//   xoshiro256**: D. Blackman, S. Vigna, "Scrambled linear pseudorandom
//     number generators", 2018, arXiv:1805.01407 (ACM TOMS 47(4), 2021);
//     reference code https://prng.di.unimi.it/xoshiro256starstar.c
//
// Only integer arithmetic and exact floating-point scalings are used, so the
// streams and Uniform01() are identical on every platform and standard
// library (no std::*_distribution, whose outputs are implementation-defined).

#include <array>
#include <cstdint>

namespace lvlin {

/// The SplitMix64 finaliser: a bijection of the 64-bit integers with good
/// avalanche (every input bit flips each output bit with probability ~1/2).
///   z ^= z >> 30; z *= 0xbf58476d1ce4e5b9; z ^= z >> 27;
///   z *= 0x94d049bb133111eb; z ^= z >> 31.
/// Does not throw.
std::uint64_t SplitMix64Mix(std::uint64_t z);

/// One step of the SplitMix64 generator: state += 0x9e3779b97f4a7c15 (the
/// golden-ratio gamma), returns SplitMix64Mix(state). Does not throw.
std::uint64_t SplitMix64Next(std::uint64_t& state);

/// A xoshiro256** generator (period 2^256 - 1). It meets the C++
/// UniformRandomBitGenerator requirements, but use Uniform01() and the
/// lvlin transforms rather than std:: distributions to stay reproducible.
class RandomStream {
 public:
  using result_type = std::uint64_t;

  /// Seeds the state with four SplitMix64Next() outputs from `key` (never
  /// all zero, since SplitMix64 outputs of distinct states are distinct).
  explicit RandomStream(std::uint64_t key);
  /// Starts from the raw xoshiro256** state {s0, s1, s2, s3}, as the
  /// reference code does (to check it against published output). Throws
  /// std::invalid_argument for the all-zero state, a fixed point.
  explicit RandomStream(const std::array<std::uint64_t, 4>& state);

  /// The next 64 random bits:
  ///   result = rotl(s1 * 5, 7) * 9, then the xoshiro256 linear step.
  result_type operator()();

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }

 private:
  std::array<std::uint64_t, 4> s_;
};

/// The stream of sample `sample_index` of the campaign with `seed`: a pure
/// function of (seed, sample_index). Does not throw.
RandomStream SampleStream(std::uint64_t seed, std::uint64_t sample_index);

/// The stream of dispersed parameter `dimension` of sample `sample`: a pure
/// function of (seed, sample, dimension), independent of SampleStream() and
/// of every other (sample, dimension) pair. Does not throw.
RandomStream StreamFor(std::uint64_t seed, std::uint64_t sample, std::uint64_t dimension);

/// A campaign-wide stream of parameter `dimension`, shared by all samples
/// (e.g. the Latin-hypercube permutation): a pure function of
/// (seed, dimension). Does not throw.
RandomStream PermutationStream(std::uint64_t seed, std::uint64_t dimension);

/// A uniform number in the open interval (0, 1) with 53-bit resolution:
/// k * 2^-53 with k = (next() >> 11) in 1 .. 2^53 - 1; k = 0 (probability
/// 2^-53) is redrawn. The support is symmetric (u and 1 - u are both
/// possible values, both exact), the mean is exactly 1/2. Does not throw.
double Uniform01(RandomStream& stream);

}  // namespace lvlin
