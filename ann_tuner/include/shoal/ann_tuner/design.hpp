#pragma once
// Design of experiments (issue 12, step 1): a maximin Latin hypercube on Table 3's four
// levels. Each column holds every level equally often (counts differ by at most one when the
// size is not a multiple of four); among such designs, column-wise swaps maximise the
// smallest distance between two rows (in level steps) and then minimise how many pairs sit at
// it. Seeded and deterministic: the same options give the same design on every machine.
#include <cstdint>
#include <set>
#include <vector>

#include "shoal/ann_tuner/parameter_space.hpp"

namespace shoal::ann_tuner {

struct DesignOptions {
  // rows; >= 2 (the paper: 80)
  std::size_t size = 80;
  std::uint64_t seed = 1;
  // random starting hypercubes, the best kept; >= 1
  int starts = 4;
  // column swaps tried per start; >= 0
  int swaps_per_start = 20000;
};

struct DesignQuality {
  std::int64_t min_distance_sq = 0;  // [level steps^2] the smallest squared distance of two rows
  std::int64_t pairs_at_min = 0;
  bool operator==(const DesignQuality&) const = default;
};

std::vector<LevelVector> maximin_latin_hypercube(const DesignOptions& options);
DesignQuality design_quality(const std::vector<LevelVector>& design);

// `count` distinct grid points drawn uniformly (seeded), none of them in `exclude`: the
// paper's "20 new sets of potentials" for the test simulations.
std::vector<LevelVector> random_grid_points(std::size_t count, std::uint64_t seed,
                                            const std::set<std::uint64_t>& exclude_grid_indices);

}  // namespace shoal::ann_tuner
