#pragma once
// Global sensitivity of the surrogate's l to the ten parameters, uniform on Table 3's
// continuous ranges: Sobol first-order indices by Saltelli's 2010 estimator
//   S_i  = mean((f(B) - f0) (f(A_B^i) - f(A))) / V     (f0 the mean of f, which lowers the variance)
// and total-order indices by Jansen's
//   ST_i = mean((f(A) - f(A_B^i))^2) / (2 V),
// with A, B two independent N x 10 sample matrices, A_B^i = A with column i from B and V the
// variance of f over A and B together (Saltelli et al. 2010, Comput. Phys. Commun. 181). The
// sampling error is the standard deviation of each index over bootstrap resamples of the N
// rows. Seeded: the same surrogate and options give the same indices.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "shoal/ann_tuner/surrogate.hpp"

namespace shoal::ann_tuner {

struct SobolOptions {
  std::size_t base_samples = 8192;  // N; the surrogate is evaluated N (10 + 2) times
  std::size_t bootstrap = 200;      // resamples for the sampling error; >= 2
  std::uint64_t seed = 1;
};

struct SobolIndices {
  std::array<double, kParameterCount> first{}, total{};
  std::array<double, kParameterCount> first_error{}, total_error{};  // bootstrap standard deviations
  double variance_m2 = 0.0;  // [m^2] Var(l) over the ranges
  std::size_t evaluations = 0;
};

// Any function of a parameter vector's rows (n x 10) to one value each.
using BatchFunction = std::function<Eigen::VectorXd(const Eigen::MatrixXd&)>;

SobolIndices sobol_indices(const BatchFunction& f, const SobolOptions& options);
SobolIndices sobol_indices(const Surrogate& surrogate, const SobolOptions& options);

// Parameters whose total-order index is at least `threshold`, most influential first; at least
// the most influential one.
std::vector<std::size_t> influential_parameters(const SobolIndices& indices, double threshold);

}  // namespace shoal::ann_tuner
