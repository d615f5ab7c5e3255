// Sobol indices against analytic values: an additive function has S_i = ST_i = its share of
// the variance; an interaction shows in the total but not the first order. Seeded.
#include <gtest/gtest.h>

#include "shoal/ann_tuner/sensitivity.hpp"

namespace shoal::ann_tuner {
namespace {

double unit(const Eigen::MatrixXd& rows, Eigen::Index r, std::size_t p) {
  return (rows(r, p) - parameters()[p].min()) / (parameters()[p].max() - parameters()[p].min());
}

TEST(Sobol, AdditiveFunctionMatchesAnalyticIndices) {
  // f = 3 u0 + 2 u8 + u9 (u uniform on [0, 1]): Var = (9 + 4 + 1) / 12, S = (9, 4, 1) / 14.
  const BatchFunction f = [](const Eigen::MatrixXd& rows) {
    Eigen::VectorXd y(rows.rows());
    for (Eigen::Index r = 0; r < rows.rows(); ++r) y(r) = 3 * unit(rows, r, 0) + 2 * unit(rows, r, 8) + unit(rows, r, 9);
    return y;
  };
  SobolOptions o;
  o.base_samples = 20000;
  const SobolIndices s = sobol_indices(f, o);
  EXPECT_NEAR(s.variance_m2, 14.0 / 12.0, 0.03);
  const double expected[kParameterCount] = {9.0 / 14, 0, 0, 0, 0, 0, 0, 0, 4.0 / 14, 1.0 / 14};
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    EXPECT_NEAR(s.first[p], expected[p], std::max(0.03, 4 * s.first_error[p])) << p;
    EXPECT_NEAR(s.total[p], expected[p], std::max(0.03, 4 * s.total_error[p])) << p;
    EXPECT_GT(s.first_error[p] + (expected[p] == 0 ? 1.0 : 0.0), 0.0);
  }
  EXPECT_EQ(influential_parameters(s, 0.05), (std::vector<std::size_t>{0, 8, 9}));
}

TEST(Sobol, InteractionShowsInTheTotalOrderOnly) {
  // f = (u0 - 1/2)(u1 - 1/2): no first-order effect, all of it interaction.
  const BatchFunction f = [](const Eigen::MatrixXd& rows) {
    Eigen::VectorXd y(rows.rows());
    for (Eigen::Index r = 0; r < rows.rows(); ++r) y(r) = (unit(rows, r, 0) - 0.5) * (unit(rows, r, 1) - 0.5);
    return y;
  };
  SobolOptions o;
  o.base_samples = 20000;
  const SobolIndices s = sobol_indices(f, o);
  EXPECT_NEAR(s.first[0], 0.0, 0.05);
  EXPECT_NEAR(s.first[1], 0.0, 0.05);
  EXPECT_NEAR(s.total[0], 1.0, 0.05);
  EXPECT_NEAR(s.total[1], 1.0, 0.05);
}

TEST(Sobol, ALargeMeanDoesNotSwampTheFirstOrder) {
  // l is ~2.5 m with centimetres of spread: f = 1000 + u0 + u1 must still give S = (1/2, 1/2).
  const BatchFunction f = [](const Eigen::MatrixXd& rows) {
    Eigen::VectorXd y(rows.rows());
    for (Eigen::Index r = 0; r < rows.rows(); ++r) y(r) = 1000.0 + unit(rows, r, 0) + unit(rows, r, 1);
    return y;
  };
  SobolOptions o;
  o.base_samples = 8192;
  const SobolIndices s = sobol_indices(f, o);
  EXPECT_NEAR(s.first[0], 0.5, 0.05);
  EXPECT_NEAR(s.first[1], 0.5, 0.05);
  EXPECT_LT(s.first_error[0], 0.02);
}

TEST(Sobol, SameSeedSameIndices) {
  const BatchFunction f = [](const Eigen::MatrixXd& rows) { return Eigen::VectorXd(rows.col(3) + rows.col(4)); };
  SobolOptions o;
  o.base_samples = 500;
  const auto a = sobol_indices(f, o);
  const auto b = sobol_indices(f, o);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.total_error, b.total_error);
}

}  // namespace
}  // namespace shoal::ann_tuner
