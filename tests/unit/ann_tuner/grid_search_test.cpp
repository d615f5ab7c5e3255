// The exhaustive search: the true minimum of a grid checked by hand, the same answer by brute
// force through Surrogate::predict, ties to the lowest grid index, and N threads == 1 thread.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shoal/ann_tuner/fann_network.hpp"
#include "shoal/ann_tuner/grid_search.hpp"
#include "shoal/ann_tuner/training.hpp"

namespace shoal::ann_tuner {
namespace {

// One hidden unit that sees only k_s (index 1) and d_O (index 8), with a linear output: l is
// a function of those two levels alone, a 4 x 4 grid worked out below by hand.
Surrogate two_parameter_surrogate() {
  NetworkWeights w;
  w.hidden = Eigen::MatrixXd::Zero(1, kParameterCount + 1);
  w.output = Eigen::VectorXd::Zero(2);
  // Inputs are Table 3's ranges on [-1, 1]: levels map to a, b in {-1, -1/3, 1/3, 1}.
  w.hidden(0, 1) = 0.3;   // k_s
  w.hidden(0, 8) = -0.5;  // d_O
  w.output(0) = 1.0;
  return Surrogate(w, table3_input_normalisation(), {0.0, 10.0});  // l = 10 / (1 + exp(-(0.3 a - 0.5 b)))
}

// By hand: l = l_opt = 5.4 at z = ln(5.4 / 4.6) = 0.1603. The sixteen z = 0.3 a - 0.5 b:
//   a = -1:   0.2, -0.133, -0.467, -0.8      a = 1/3: 0.6, 0.267, -0.067, -0.4
//   a = -1/3: 0.4,  0.067, -0.267, -0.6      a = 1:   0.8, 0.467,  0.133, -0.2
// (columns b = -1, -1/3, 1/3, 1). Nearest in l: z = 0.133 (l = 5.333, delta 0.067) at k_s
// level 3, d_O level 2; then z = 0.2 (l = 5.498, delta 0.098) at levels 0, 0; then z = 0.067
// (l = 5.167, delta 0.233) at levels 1, 1. Every other parameter has no weight, so every
// level of theirs ties exactly and the lowest grid index puts them all at level 0.
double l_of(double z) { return 10.0 / (1.0 + std::exp(-z)); }

LevelVector with(std::uint8_t k_s, std::uint8_t d_o) {
  LevelVector levels{};
  levels[1] = k_s;
  levels[8] = d_o;
  return levels;
}

TEST(GridSearch, FindsTheHandCheckedMinimum) {
  const Surrogate s = two_parameter_surrogate();
  GridSearchOptions o;
  o.l_opt_m = 5.4;
  const auto best = exhaustive_search(s, o);
  ASSERT_EQ(best.size(), 1u);
  EXPECT_EQ(best[0].grid_index, grid_index_of(with(3, 2)));
  EXPECT_NEAR(best[0].l_m, l_of(0.3 - 0.5 / 3.0), 1e-12);
  EXPECT_NEAR(best[0].delta_m, 5.4 - l_of(0.3 - 0.5 / 3.0), 1e-12);
}

TEST(GridSearch, GroupsGiveTheBestOfEachCombination) {
  const Surrogate s = two_parameter_surrogate();
  GridSearchOptions o;
  o.l_opt_m = 5.4;
  o.group_by = {1, 8};
  o.max_results = 16;
  const auto best = exhaustive_search(s, o);
  ASSERT_EQ(best.size(), 16u);
  EXPECT_EQ(best[0].grid_index, grid_index_of(with(3, 2)));
  EXPECT_EQ(best[1].grid_index, grid_index_of(with(0, 0)));
  EXPECT_EQ(best[2].grid_index, grid_index_of(with(1, 1)));
  EXPECT_NEAR(best[1].delta_m, l_of(0.2) - 5.4, 1e-12);
  for (std::size_t i = 1; i < best.size(); ++i) EXPECT_LE(best[i - 1].delta_m, best[i].delta_m);
}

Surrogate random_surrogate(std::uint64_t seed, int h) {
  std::mt19937_64 rng(seed);
  FannNetwork network(h);
  network.set_weights(random_weights(network.weight_count(), 1.0, rng));
  return Surrogate(network.export_weights(), table3_input_normalisation(), {2.5, 0.7});
}

TEST(GridSearch, AgreesWithBruteForceAndEveryThreadCount) {
  const Surrogate s = random_surrogate(21, 12);
  GridSearchOptions o;
  o.l_opt_m = 2.6;
  // Brute force through the plain evaluator.
  std::uint64_t brute_index = 0;
  double brute_delta = INFINITY;
  for (std::uint64_t i = 0; i < kGridSize; ++i) {
    const double d = std::abs(s.predict(values_of(levels_of_grid_index(i))) - o.l_opt_m);
    if (d < brute_delta) {
      brute_delta = d;
      brute_index = i;
    }
  }
  o.threads = 1;
  const auto one = exhaustive_search(s, o);
  EXPECT_EQ(one[0].grid_index, brute_index);
  EXPECT_NEAR(one[0].delta_m, brute_delta, 1e-12);
  for (unsigned threads : {2u, 3u, 7u}) {
    o.threads = threads;
    const auto n = exhaustive_search(s, o);
    EXPECT_EQ(n[0].grid_index, one[0].grid_index) << threads << " threads";
    EXPECT_EQ(n[0].delta_m, one[0].delta_m) << threads << " threads";  // bit for bit
  }
  const auto all1 = predict_grid(s, 1);
  const auto all3 = predict_grid(s, 3);
  EXPECT_EQ(all1, all3);
  for (std::uint64_t i : std::vector<std::uint64_t>{0, 12345, 777777, kGridSize - 1}) {
    EXPECT_NEAR(all1[i], s.predict(values_of(levels_of_grid_index(i))), 1e-12);
  }
}

}  // namespace
}  // namespace shoal::ann_tuner
