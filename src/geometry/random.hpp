// Reproducible random numbers, independent of the standard library's distributions.
//
// std::uniform_real_distribution and friends are allowed to differ between library
// implementations, so a seed would not give the same grains everywhere. polydem draws
// from SplitMix64 (Steele, Lea, Flood 2014) and converts bits itself. Each grain gets
// its own stream seeded from (run seed, grain tag), so the shape of grain 17 does not
// depend on how many grains were generated before it or in which order.
#pragma once

#include <cstdint>

namespace polydem {

class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) : state_(seed) {}

  /// Stream for one (seed, tag): the tag is mixed in, so neighbouring tags give
  /// unrelated streams.
  static constexpr SplitMix64 forStream(std::uint64_t seed, std::uint64_t tag) {
    SplitMix64 mixer(seed ^ (0x9e3779b97f4a7c15ULL * (tag + 1)));
    return SplitMix64(mixer.next());
  }

  constexpr std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  /// Uniform in [0, 1), 53 random bits.
  constexpr double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  /// Uniform integer in [lo, hi], by rejection so that no value is favoured.
  constexpr int uniformInt(int lo, int hi) {
    const std::uint64_t range = static_cast<std::uint64_t>(hi - lo) + 1;
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % range;
    std::uint64_t draw = next();
    while (draw >= limit) draw = next();
    return lo + static_cast<int>(draw % range);
  }

 private:
  std::uint64_t state_;
};

}  // namespace polydem
