#pragma once
// The exhaustive search (eqs. 22-23): every one of the 4^10 grid points through the surrogate,
// the minimum of delta = |l - l_opt|, on N threads. Ties go to the lowest grid index, and every
// point is evaluated the same way whatever the thread count, so N threads and one thread give
// the same answer, bit for bit.
//
// The kernel: a hidden unit's sum is separable over the inputs, so the contributions of the
// last four parameters' 256 level combinations are tabulated once and each block of 256 grid
// points (the first six parameters fixed) is one h x 256 array operation (Eigen, vectorised exp).
#include <cstdint>
#include <vector>

#include "shoal/ann_tuner/surrogate.hpp"

namespace shoal::ann_tuner {

struct GridPoint {
  std::uint64_t grid_index = 0;
  double l_m = 0.0;      // [m] predicted
  double delta_m = 0.0;  // [m] |l - l_opt|
};

struct GridSearchOptions {
  double l_opt_m = 2.6;  // [m] eq. 22
  unsigned threads = 1;  // >= 1
  // Parameters (eq. 19 indices) whose level combinations are kept apart: the result holds the
  // best point of each combination, best first. Empty: one group, the overall optimum.
  std::vector<std::size_t> group_by;
  std::size_t max_results = 10;  // how many groups' best points to return
};

// Best first by (delta, grid index).
std::vector<GridPoint> exhaustive_search(const Surrogate& surrogate, const GridSearchOptions& options);

// Every grid point's prediction, in grid-index order, through the same kernel (for plots).
std::vector<double> predict_grid(const Surrogate& surrogate, unsigned threads);

}  // namespace shoal::ann_tuner
