// NLopt on the continuous ranges: finds a known minimum inside the box, keeps to its budget,
// and scores a failed run with the stated penalty.
#include <gtest/gtest.h>

#include "shoal/ann_tuner/optimisation.hpp"

namespace shoal::ann_tuner {
namespace {

ParameterVector middle() {
  ParameterVector v{};
  for (std::size_t p = 0; p < kParameterCount; ++p) v[p] = 0.5 * (parameters()[p].min() + parameters()[p].max());
  return v;
}

TEST(Optimisation, FindsTheMinimumOfASmoothFunction) {
  // l = l_opt exactly at R = 4.8, d_O = 17.3 (the other parameters do not matter).
  const LFunction l = [](const ParameterVector& x, std::string&) {
    return std::optional<double>(2.6 + 0.5 * (x[0] - 4.8) * (x[0] - 4.8) + 0.2 * (x[8] - 17.3) * (x[8] - 17.3));
  };
  OptimisationOptions o;
  o.max_evaluations = 3000;
  const auto r = minimise_delta(l, middle(), o);
  EXPECT_LT(r.best_delta_m, 1e-4);
  EXPECT_NEAR(r.best[0], 4.8, 0.02);
  EXPECT_NEAR(r.best[8], 17.3, 0.03);
}

TEST(Optimisation, KeepsToTheBudgetAndPenalisesFailures) {
  int calls = 0;
  const LFunction l = [&](const ParameterVector& x, std::string& note) -> std::optional<double> {
    ++calls;
    if (x[0] > 5.0) {
      note = "failed";
      return std::nullopt;
    }
    return 2.0 + x[1] / 10.0;
  };
  OptimisationOptions o;
  o.max_evaluations = 15;
  o.failed_run_penalty_m = 10.0;
  const auto r = minimise_delta(l, middle(), o);
  EXPECT_EQ(calls, 15);
  EXPECT_EQ(r.history.size(), 15u);
  for (const auto& e : r.history) {
    if (!e.l_m) {
      EXPECT_EQ(e.delta_m, 10.0);
    }
    for (std::size_t p = 0; p < kParameterCount; ++p) {
      EXPECT_GE(e.values[p], parameters()[p].min());
      EXPECT_LE(e.values[p], parameters()[p].max());
    }
  }
  EXPECT_LE(r.best[0], 5.0);
}

}  // namespace
}  // namespace shoal::ann_tuner
