#include "shoal/ann_tuner/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace shoal::ann_tuner {
namespace {

struct Estimate {
  std::array<double, kParameterCount> first{}, total{};
  double variance = 0.0;
};

// The estimators over the rows `rows` of fA, fB and fAB (N x 10).
Estimate estimate(const Eigen::VectorXd& fA, const Eigen::VectorXd& fB, const Eigen::MatrixXd& fAB,
                  const std::vector<std::size_t>& rows) {
  const double n = static_cast<double>(rows.size());
  double mean = 0.0;
  for (std::size_t r : rows) mean += fA(r) + fB(r);
  mean /= 2.0 * n;
  double variance = 0.0;
  for (std::size_t r : rows) variance += (fA(r) - mean) * (fA(r) - mean) + (fB(r) - mean) * (fB(r) - mean);
  variance /= 2.0 * n - 1.0;
  Estimate e;
  e.variance = variance;
  for (std::size_t i = 0; i < kParameterCount; ++i) {
    double first = 0.0, total = 0.0;
    for (std::size_t r : rows) {
      const double d = fAB(r, i) - fA(r);
      // f(B) centred: the same estimate in expectation, far less variance when |mean| >> sd
      // (l is ~2.5 m with a spread of centimetres).
      first += (fB(r) - mean) * d;
      total += d * d;
    }
    e.first[i] = variance > 0 ? first / n / variance : 0.0;
    e.total[i] = variance > 0 ? total / (2.0 * n) / variance : 0.0;
  }
  return e;
}

}  // namespace

SobolIndices sobol_indices(const BatchFunction& f, const SobolOptions& options) {
  if (options.base_samples < 2 || options.bootstrap < 2) throw std::invalid_argument("Sobol needs N >= 2 and >= 2 resamples");
  const auto n = static_cast<Eigen::Index>(options.base_samples);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::MatrixXd A(n, kParameterCount), B(n, kParameterCount);
  for (Eigen::Index r = 0; r < n; ++r) {
    for (std::size_t p = 0; p < kParameterCount; ++p) {
      const Parameter& parameter = parameters()[p];
      A(r, p) = parameter.min() + unit(rng) * (parameter.max() - parameter.min());
      B(r, p) = parameter.min() + unit(rng) * (parameter.max() - parameter.min());
    }
  }
  const Eigen::VectorXd fA = f(A);
  const Eigen::VectorXd fB = f(B);
  Eigen::MatrixXd fAB(n, kParameterCount);
  for (std::size_t i = 0; i < kParameterCount; ++i) {
    Eigen::MatrixXd ABi = A;
    ABi.col(i) = B.col(i);
    fAB.col(i) = f(ABi);
  }
  std::vector<std::size_t> rows(static_cast<std::size_t>(n));
  std::iota(rows.begin(), rows.end(), 0);
  const Estimate point = estimate(fA, fB, fAB, rows);

  // Bootstrap: the same estimators over N rows drawn with replacement.
  std::array<double, kParameterCount> sum_first{}, sum_first_sq{}, sum_total{}, sum_total_sq{};
  std::uniform_int_distribution<std::size_t> pick(0, rows.size() - 1);
  std::vector<std::size_t> resample(rows.size());
  for (std::size_t b = 0; b < options.bootstrap; ++b) {
    for (std::size_t& r : resample) r = pick(rng);
    const Estimate e = estimate(fA, fB, fAB, resample);
    for (std::size_t i = 0; i < kParameterCount; ++i) {
      sum_first[i] += e.first[i];
      sum_first_sq[i] += e.first[i] * e.first[i];
      sum_total[i] += e.total[i];
      sum_total_sq[i] += e.total[i] * e.total[i];
    }
  }
  SobolIndices out;
  const double m = static_cast<double>(options.bootstrap);
  for (std::size_t i = 0; i < kParameterCount; ++i) {
    out.first[i] = point.first[i];
    out.total[i] = point.total[i];
    out.first_error[i] = std::sqrt(std::max(0.0, (sum_first_sq[i] - sum_first[i] * sum_first[i] / m) / (m - 1.0)));
    out.total_error[i] = std::sqrt(std::max(0.0, (sum_total_sq[i] - sum_total[i] * sum_total[i] / m) / (m - 1.0)));
  }
  out.variance_m2 = point.variance;
  out.evaluations = static_cast<std::size_t>(n) * (kParameterCount + 2);
  return out;
}

SobolIndices sobol_indices(const Surrogate& surrogate, const SobolOptions& options) {
  return sobol_indices([&](const Eigen::MatrixXd& rows) { return surrogate.predict_rows(rows); }, options);
}

std::vector<std::size_t> influential_parameters(const SobolIndices& indices, double threshold) {
  std::vector<std::size_t> order(kParameterCount);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return indices.total[a] > indices.total[b]; });
  std::vector<std::size_t> out;
  for (std::size_t p : order) {
    if (indices.total[p] >= threshold || out.empty()) out.push_back(p);
  }
  return out;
}

}  // namespace shoal::ann_tuner
