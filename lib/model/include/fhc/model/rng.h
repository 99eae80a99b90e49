// Deterministic random numbers for the simulated sensors.
//
// std::normal_distribution is implementation-defined (libstdc++ and libc++ differ, and may
// change between versions), so the rig carries its own generator: SplitMix64 expands the
// user's seed into state, xoshiro256++ (Blackman & Vigna 2019) produces the stream, and
// Box–Muller turns uniform pairs into standard normals. The same seed gives the same
// stream on every platform whose libm returns the same log/sin/cos (glibc does for a given
// version; the integer part is exact everywhere).
#pragma once

#include <cmath>
#include <cstdint>

#include "fhc/core/units.h"

namespace fhc::model {

/// SplitMix64 (Steele, Lea & Flood 2014): used only to seed xoshiro from one 64-bit seed,
/// as its authors recommend, so nearby seeds give unrelated streams.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  constexpr std::uint64_t Next() noexcept {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

 private:
  std::uint64_t state_;
};

/// xoshiro256++ 1.0: 256-bit state, period 2^256 − 1, passes BigCrush.
class Xoshiro256 {
 public:
  explicit constexpr Xoshiro256(std::uint64_t seed = 0) noexcept { Seed(seed); }

  constexpr void Seed(std::uint64_t seed) noexcept {
    SplitMix64 expander(seed);
    for (auto& word : s_) word = expander.Next();
  }

  constexpr std::uint64_t Next() noexcept {
    const std::uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  /// Uniform in the open interval (0, 1): the top 53 bits plus half an ulp, so log(u) in
  /// Box–Muller is always finite.
  constexpr double UniformOpen() noexcept {
    return (static_cast<double>(Next() >> 11) + 0.5) * 0x1.0p-53;
  }

 private:
  static constexpr std::uint64_t Rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  std::uint64_t s_[4] = {};
};

/// Standard normal samples by the Box–Muller transform; each uniform pair gives two
/// samples, the second is kept for the next call.
class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed = 0) noexcept : uniform_(seed) {}

  void Seed(std::uint64_t seed) noexcept {
    uniform_.Seed(seed);
    has_spare_ = false;
  }

  double Next() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2.0 * std::log(uniform_.UniformOpen()));
    const double angle = 2.0 * kPi * uniform_.UniformOpen();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  Xoshiro256 uniform_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace fhc::model
