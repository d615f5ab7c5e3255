// The design: a balanced Latin hypercube on the levels, no two rows equal, space-filling
// (better than its random start), deterministic by seed.
#include <gtest/gtest.h>

#include <set>

#include "shoal/ann_tuner/design.hpp"

namespace shoal::ann_tuner {
namespace {

TEST(Design, BalancedDistinctAndDeterministic) {
  DesignOptions o;  // 80 rows, the paper's size
  const auto design = maximin_latin_hypercube(o);
  ASSERT_EQ(design.size(), 80u);
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    int count[kLevelCount] = {};
    for (const auto& row : design) ++count[row[p]];
    for (int c : count) EXPECT_EQ(c, 20) << "parameter " << p;
  }
  std::set<std::uint64_t> distinct;
  for (const auto& row : design) distinct.insert(grid_index_of(row));
  EXPECT_EQ(distinct.size(), design.size());
  EXPECT_EQ(maximin_latin_hypercube(o), design);
  o.seed = 2;
  EXPECT_NE(maximin_latin_hypercube(o), design);
}

TEST(Design, SwapsMakeItMoreSpaceFilling) {
  DesignOptions random_start;
  random_start.swaps_per_start = 0;
  random_start.starts = 1;
  DesignOptions maximin = random_start;
  maximin.swaps_per_start = 20000;
  const auto a = design_quality(maximin_latin_hypercube(random_start));
  const auto b = design_quality(maximin_latin_hypercube(maximin));
  EXPECT_TRUE(b.min_distance_sq > a.min_distance_sq ||
              (b.min_distance_sq == a.min_distance_sq && b.pairs_at_min < a.pairs_at_min));
  EXPECT_GE(b.min_distance_sq, 8);  // measured 10-11 for 80 rows; 8 leaves a margin
}

TEST(Design, UnevenSizesStayWithinOneOfBalanced) {
  DesignOptions o;
  o.size = 10;
  for (const auto& row : maximin_latin_hypercube(o)) {
    for (auto level : row) EXPECT_LT(level, kLevelCount);
  }
  const auto design = maximin_latin_hypercube(o);
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    int count[kLevelCount] = {};
    for (const auto& row : design) ++count[row[p]];
    for (int c : count) EXPECT_TRUE(c == 2 || c == 3);
  }
}

TEST(Design, RandomGridPointsAvoidTheDesign) {
  std::set<std::uint64_t> used;
  for (const auto& row : maximin_latin_hypercube({})) used.insert(grid_index_of(row));
  const auto test = random_grid_points(20, 5, used);
  std::set<std::uint64_t> seen;
  for (const auto& row : test) {
    EXPECT_FALSE(used.count(grid_index_of(row)));
    EXPECT_TRUE(seen.insert(grid_index_of(row)).second);
  }
  EXPECT_EQ(random_grid_points(20, 5, used), test);
}

}  // namespace
}  // namespace shoal::ann_tuner
