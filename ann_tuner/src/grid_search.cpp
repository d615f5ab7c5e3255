#include "shoal/ann_tuner/grid_search.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <thread>

namespace shoal::ann_tuner {
namespace {

constexpr std::size_t kInnerParameters = 4;
constexpr std::size_t kOuterParameters = kParameterCount - kInnerParameters;
constexpr std::uint64_t kBlockSize = 1u << (2 * kInnerParameters);  // 256 points
constexpr std::uint64_t kBlockCount = kGridSize / kBlockSize;        // 4096 blocks

// The tabulated first layer: per outer parameter and level an h-vector, and the h x 256 sums
// of the inner parameters with the biases.
class GridKernel {
 public:
  explicit GridKernel(const Surrogate& surrogate) : s_(surrogate) {
    const NetworkWeights& w = surrogate.weights();
    const Eigen::Index h = w.hidden.rows();
    for (std::size_t p = 0; p < kParameterCount; ++p) {
      for (std::size_t j = 0; j < kLevelCount; ++j) {
        const double x = surrogate.input_normalisation()[p].to_normalised(parameters()[p].levels[j]);
        contribution_[p][j] = w.hidden.col(static_cast<Eigen::Index>(p)) * x;
      }
    }
    inner_.resize(h, static_cast<Eigen::Index>(kBlockSize));
    for (std::uint64_t k = 0; k < kBlockSize; ++k) {
      Eigen::VectorXd sum = w.hidden.col(kParameterCount);
      const LevelVector levels = levels_of_grid_index(k);
      for (std::size_t p = kOuterParameters; p < kParameterCount; ++p) sum += contribution_[p][levels[p]];
      inner_.col(static_cast<Eigen::Index>(k)) = sum;
    }
    output_ = w.output.head(h);
    output_bias_ = w.output(h);
  }

  // The predictions of block b (grid indices b*256 .. b*256+255) into out[0..255].
  void block(std::uint64_t b, Eigen::ArrayXXd& sums, double* out) const {
    const LevelVector levels = levels_of_grid_index(b * kBlockSize);
    Eigen::VectorXd outer = Eigen::VectorXd::Zero(inner_.rows());
    for (std::size_t p = 0; p < kOuterParameters; ++p) outer += contribution_[p][levels[p]];
    sums = (inner_.colwise() + outer).array();
    s_.activate_hidden(sums);
    const NetworkWeights& w = s_.weights();
    const Normalisation& y = s_.output_normalisation();
    Eigen::Map<Eigen::RowVectorXd> result(out, static_cast<Eigen::Index>(kBlockSize));
    result = output_.transpose() * sums.matrix();
    const double max_sum = 150.0 / w.output_steepness;  // FANN's clamp, as Surrogate::clamp_output
    result = (y.offset + y.scale * (w.output_steepness * (result.array() + output_bias_)).max(-max_sum).min(max_sum)).matrix();
  }

 private:
  const Surrogate& s_;
  Eigen::VectorXd contribution_[kParameterCount][kLevelCount];
  Eigen::MatrixXd inner_;
  Eigen::VectorXd output_;
  double output_bias_ = 0.0;
};

bool before(const GridPoint& a, const GridPoint& b) {
  return a.delta_m < b.delta_m || (a.delta_m == b.delta_m && a.grid_index < b.grid_index);
}

// Runs work(first_block, last_block) on `threads` contiguous ranges of whole blocks.
void parallel_blocks(unsigned threads, const std::function<void(unsigned, std::uint64_t, std::uint64_t)>& work) {
  if (threads < 1) throw std::invalid_argument("the search needs at least one thread");
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) {
    const std::uint64_t first = kBlockCount * t / threads;
    const std::uint64_t last = kBlockCount * (t + 1) / threads;
    pool.emplace_back(work, t, first, last);
  }
  for (std::thread& thread : pool) thread.join();
}

}  // namespace

std::vector<GridPoint> exhaustive_search(const Surrogate& surrogate, const GridSearchOptions& options) {
  for (std::size_t p : options.group_by) {
    if (p >= kParameterCount) throw std::invalid_argument("group_by names no parameter");
  }
  const GridKernel kernel(surrogate);
  const std::size_t groups = std::size_t{1} << (2 * options.group_by.size());
  const GridPoint none{std::numeric_limits<std::uint64_t>::max(), 0.0, std::numeric_limits<double>::infinity()};
  std::vector<std::vector<GridPoint>> best(options.threads, std::vector<GridPoint>(groups, none));
  parallel_blocks(options.threads, [&](unsigned t, std::uint64_t first, std::uint64_t last) {
    Eigen::ArrayXXd sums;
    double l[kBlockSize];
    std::vector<GridPoint>& mine = best[t];
    for (std::uint64_t b = first; b < last; ++b) {
      kernel.block(b, sums, l);
      for (std::uint64_t k = 0; k < kBlockSize; ++k) {
        const std::uint64_t index = b * kBlockSize + k;
        std::size_t group = 0;
        for (std::size_t p : options.group_by) {
          group = (group << 2) | ((index >> (2 * (kParameterCount - 1 - p))) & 3u);
        }
        const GridPoint point{index, l[k], std::abs(l[k] - options.l_opt_m)};
        if (before(point, mine[group])) mine[group] = point;
      }
    }
  });
  std::vector<GridPoint> merged(groups, none);
  for (const auto& mine : best) {
    for (std::size_t g = 0; g < groups; ++g) {
      if (before(mine[g], merged[g])) merged[g] = mine[g];
    }
  }
  std::sort(merged.begin(), merged.end(), before);
  merged.resize(std::min(merged.size(), options.max_results));
  return merged;
}

std::vector<double> predict_grid(const Surrogate& surrogate, unsigned threads) {
  const GridKernel kernel(surrogate);
  std::vector<double> all(kGridSize);
  parallel_blocks(threads, [&](unsigned, std::uint64_t first, std::uint64_t last) {
    Eigen::ArrayXXd sums;
    for (std::uint64_t b = first; b < last; ++b) kernel.block(b, sums, all.data() + b * kBlockSize);
  });
  return all;
}

}  // namespace shoal::ann_tuner
