#include "lib/random_stream.h"

#include <initializer_list>
#include <stdexcept>

namespace lvlin {
namespace {

// Domain tags keep the three stream families apart: StreamFor(seed, i, d)
// and PermutationStream(seed, d) can never share a key with SampleStream().
constexpr std::uint64_t kSampleDomain = 0x73616d706c650001;       // "sample"
constexpr std::uint64_t kDimensionDomain = 0x64696d656e730002;    // "dimens"
constexpr std::uint64_t kPermutationDomain = 0x7065726d75740003;  // "permut"
constexpr std::uint64_t kGoldenGamma = 0x9e3779b97f4a7c15;

constexpr std::uint64_t RotateLeft(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

// Absorbs the words one at a time: h <- mix((h ^ w) + gamma). Each step is a
// bijection of h for a fixed word and of the word for a fixed h, and the
// order of the words matters, so (i, d) and (d, i) give different keys.
std::uint64_t HashWords(std::initializer_list<std::uint64_t> words) {
  std::uint64_t h = 0;
  for (const std::uint64_t w : words) h = SplitMix64Mix((h ^ w) + kGoldenGamma);
  return h;
}

}  // namespace

std::uint64_t SplitMix64Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9;
  z = (z ^ (z >> 27)) * 0x94d049bb133111eb;
  return z ^ (z >> 31);
}

std::uint64_t SplitMix64Next(std::uint64_t& state) {
  state += kGoldenGamma;
  return SplitMix64Mix(state);
}

RandomStream::RandomStream(std::uint64_t key) {
  for (std::uint64_t& word : s_) word = SplitMix64Next(key);
}

RandomStream::RandomStream(const std::array<std::uint64_t, 4>& state) : s_(state) {
  if (s_ == std::array<std::uint64_t, 4>{}) throw std::invalid_argument("xoshiro256** state must not be all zero");
}

RandomStream::result_type RandomStream::operator()() {
  const std::uint64_t result = RotateLeft(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = RotateLeft(s_[3], 45);
  return result;
}

RandomStream SampleStream(std::uint64_t seed, std::uint64_t sample_index) {
  return RandomStream(HashWords({kSampleDomain, seed, sample_index}));
}

RandomStream StreamFor(std::uint64_t seed, std::uint64_t sample, std::uint64_t dimension) {
  return RandomStream(HashWords({kDimensionDomain, seed, sample, dimension}));
}

RandomStream PermutationStream(std::uint64_t seed, std::uint64_t dimension) {
  return RandomStream(HashWords({kPermutationDomain, seed, dimension}));
}

double Uniform01(RandomStream& stream) {
  constexpr double kTwoToMinus53 = 0x1p-53;
  std::uint64_t k = 0;
  while (k == 0) k = stream() >> 11;  // the top 53 bits
  return static_cast<double>(k) * kTwoToMinus53;
}

}  // namespace lvlin
