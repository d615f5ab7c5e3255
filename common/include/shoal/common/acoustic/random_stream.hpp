#pragma once
// The random streams of every component (DESIGN.md, "Time and the lockstep protocol": every
// random stream is derived from (scenario seed, component, sensor)): the channel's losses,
// physics' sensor noise. One stream per purpose, e.g. (seed, "comms", "loss/rosv->v0") for
// the losses on one directed link, created once and
// drawn from in order: never re-seeded per packet (DESIGN.md, "Known mistakes ... an RNG
// re-seeded for every packet").
//
// The generator and the conversion to [0, 1) are written out here instead of taken from
// <random>'s distributions, whose output the standard leaves to each library: the same seed
// gives the same draws on every build.
#include <array>
#include <cstdint>
#include <string_view>

namespace shoal {

// A 64-bit seed from (scenario seed, component, purpose): FNV-1a over the two names, mixed
// with the seed through SplitMix64. Distinct names give unrelated streams.
std::uint64_t derive_seed(std::uint64_t seed, std::string_view component, std::string_view purpose);

// xoshiro256** 1.0 (Blackman and Vigna, 2018), its state filled from SplitMix64 of the seed.
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed);
  RandomStream(std::uint64_t seed, std::string_view component, std::string_view purpose)
      : RandomStream(derive_seed(seed, component, purpose)) {}

  std::uint64_t next();
  // Uniform in [0, 1), from the top 53 bits of one draw.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // True with probability p; always consumes exactly one draw (p <= 0: never, p >= 1: always).
  bool bernoulli(double p) { return uniform() < p; }

 private:
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace shoal
