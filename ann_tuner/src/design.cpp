#include "shoal/ann_tuner/design.hpp"

#include <algorithm>
#include <limits>
#include <random>
#include <stdexcept>

namespace shoal::ann_tuner {
namespace {

std::int64_t distance_sq(const LevelVector& a, const LevelVector& b) {
  std::int64_t sum = 0;
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    const int d = int(a[p]) - int(b[p]);
    sum += d * d;
  }
  return sum;
}

// Better = a larger smallest distance, then fewer pairs at it.
bool better_or_equal(const DesignQuality& a, const DesignQuality& b) {
  if (a.min_distance_sq != b.min_distance_sq) return a.min_distance_sq > b.min_distance_sq;
  return a.pairs_at_min <= b.pairs_at_min;
}


// The pairwise squared distances of a design and their histogram, updated per swap in O(n).
class DistanceBook {
 public:
  explicit DistanceBook(const std::vector<LevelVector>& design)
      : n_(design.size()), distance_(n_ * n_, 0), histogram_(kMaxDistanceSq + 1, 0) {
    for (std::size_t i = 0; i < n_; ++i) {
      for (std::size_t j = i + 1; j < n_; ++j) set(i, j, distance_sq(design[i], design[j]), +1);
    }
  }
  // Rows a and b changed: recount every pair with one of them.
  void update(const std::vector<LevelVector>& design, std::size_t a, std::size_t b) {
    for (std::size_t row : {a, b}) {
      for (std::size_t j = 0; j < n_; ++j) {
        if (j == row || (row == b && j == a)) continue;
        set(row, j, at(row, j), -1);
        set(row, j, distance_sq(design[row], design[j]), +1);
      }
    }
  }
  DesignQuality quality() const {
    for (std::size_t d = 0; d < histogram_.size(); ++d) {
      if (histogram_[d] > 0) return {static_cast<std::int64_t>(d), histogram_[d]};
    }
    return {0, 0};
  }

 private:
  static constexpr std::int64_t kMaxDistanceSq = 9 * kParameterCount;  // (levels - 1)^2 per column
  std::int64_t at(std::size_t i, std::size_t j) const { return distance_[i * n_ + j]; }
  void set(std::size_t i, std::size_t j, std::int64_t d, int count) {
    if (count > 0) {
      distance_[i * n_ + j] = d;
      distance_[j * n_ + i] = d;
    }
    histogram_[static_cast<std::size_t>(d)] += count;
  }
  std::size_t n_;
  std::vector<std::int64_t> distance_;
  std::vector<std::int64_t> histogram_;
};

}  // namespace

DesignQuality design_quality(const std::vector<LevelVector>& design) {
  DesignQuality quality{std::numeric_limits<std::int64_t>::max(), 0};
  for (std::size_t i = 0; i < design.size(); ++i) {
    for (std::size_t j = i + 1; j < design.size(); ++j) {
      const std::int64_t d = distance_sq(design[i], design[j]);
      if (d < quality.min_distance_sq) {
        quality = {d, 1};
      } else if (d == quality.min_distance_sq) {
        ++quality.pairs_at_min;
      }
    }
  }
  if (design.size() < 2) quality = {0, 0};
  return quality;
}

std::vector<LevelVector> maximin_latin_hypercube(const DesignOptions& options) {
  if (options.size < 2) throw std::invalid_argument("a design needs at least 2 rows");
  if (options.starts < 1) throw std::invalid_argument("a design needs at least 1 start");
  const std::size_t n = options.size;
  std::mt19937_64 rng(options.seed);
  std::vector<LevelVector> best;
  DesignQuality best_quality{};
  for (int start = 0; start < options.starts; ++start) {
    // A random balanced hypercube: column p is a permutation of the levels repeated n/4 times.
    std::vector<LevelVector> design(n);
    for (std::size_t p = 0; p < kParameterCount; ++p) {
      std::vector<std::uint8_t> column(n);
      for (std::size_t i = 0; i < n; ++i) column[i] = static_cast<std::uint8_t>(i * kLevelCount / n);
      std::shuffle(column.begin(), column.end(), rng);
      for (std::size_t i = 0; i < n; ++i) design[i][p] = column[i];
    }
    // Swaps within a column keep it balanced; keep those that leave the design no worse.
    DistanceBook book(design);
    DesignQuality quality = book.quality();
    std::uniform_int_distribution<std::size_t> pick_row(0, n - 1);
    std::uniform_int_distribution<std::size_t> pick_column(0, kParameterCount - 1);
    for (int s = 0; s < options.swaps_per_start; ++s) {
      const std::size_t p = pick_column(rng);
      const std::size_t a = pick_row(rng);
      const std::size_t b = pick_row(rng);
      if (design[a][p] == design[b][p]) continue;
      std::swap(design[a][p], design[b][p]);
      book.update(design, a, b);
      const DesignQuality trial = book.quality();
      if (better_or_equal(trial, quality)) {
        quality = trial;
      } else {
        std::swap(design[a][p], design[b][p]);
        book.update(design, a, b);
      }
    }
    if (best.empty() || (better_or_equal(quality, best_quality) && !(quality == best_quality))) {
      best = design;
      best_quality = quality;
    }
  }
  return best;
}

std::vector<LevelVector> random_grid_points(std::size_t count, std::uint64_t seed,
                                            const std::set<std::uint64_t>& exclude_grid_indices) {
  if (count + exclude_grid_indices.size() > kGridSize) throw std::invalid_argument("not enough grid points left");
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::uint64_t> pick(0, kGridSize - 1);
  std::set<std::uint64_t> taken = exclude_grid_indices;
  std::vector<LevelVector> points;
  while (points.size() < count) {
    const std::uint64_t index = pick(rng);
    if (taken.insert(index).second) points.push_back(levels_of_grid_index(index));
  }
  return points;
}

}  // namespace shoal::ann_tuner
