#pragma once
// The lockstep probe: a leader (the physics role) and followers (the agent role) that run the
// real protocol of DESIGN.md over DDS — start gate, Tick with the live set, barriers, `last` —
// with outputs that depend on a seeded random stream and on every follower's previous output,
// so that any lost, doubled or reordered sample changes the records.
#include <cstdint>
#include <random>
#include <span>
#include <string>

#include "shoal/common/lockstep.hpp"

namespace shoal::probe {

inline constexpr double kTickS = 0.02;

inline std::string follower_name(int replica) { return "follower-" + std::to_string(replica); }
inline lockstep::ProducerId follower_id(int replica) { return static_cast<lockstep::ProducerId>(replica + 1); }

// Follower i's output at tick k: its own random draw plus half the mean of the previous outputs.
class FollowerCore {
 public:
  FollowerCore(uint64_t seed, lockstep::ProducerId id) : rng_(seed * 1000003u + id) {}
  double step(std::span<const double> previous_outputs) {
    double sum = 0;
    for (double v : previous_outputs) sum += v;
    const double mean = previous_outputs.empty() ? 0.0 : sum / static_cast<double>(previous_outputs.size());
    return std::uniform_real_distribution<double>(0.0, 1.0)(rng_) + 0.5 * mean;
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace shoal::probe
