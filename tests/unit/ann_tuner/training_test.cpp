// Training: a small error on a known smooth 10-input function; the same seed gives the same
// network bit for bit (and another seed another); early stopping stops and keeps the best.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shoal/ann_tuner/training.hpp"

namespace shoal::ann_tuner {
namespace {

// A smooth function of all ten parameters, ~1 m of range like l.
double smooth(const ParameterVector& v) {
  double s = 2.0;
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    const Parameter& q = parameters()[p];
    const double u = (v[p] - q.min()) / (q.max() - q.min());  // [0, 1]
    s += (0.25 / (1.0 + p)) * std::sin(1.5 * u + 0.3 * p);
  }
  return s;
}

std::vector<TrainingSample> samples_of(std::size_t n, std::uint64_t seed, double noise = 0.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<TrainingSample> out;
  for (std::size_t i = 0; i < n; ++i) {
    ParameterVector v{};
    for (std::size_t p = 0; p < kParameterCount; ++p) {
      v[p] = parameters()[p].min() + u(rng) * (parameters()[p].max() - parameters()[p].min());
    }
    out.push_back({v, smooth(v) + noise * gauss(rng), i});
  }
  return out;
}

TrainingOptions quick_options() {
  TrainingOptions o;
  o.hidden_candidates = {6, 9};
  o.restarts = 2;
  o.max_epochs = 400;
  o.patience_epochs = 60;
  return o;
}

TEST(Training, ReachesASmallErrorOnASmoothFunction) {
  const auto samples = samples_of(300, 1);
  const TrainedSurrogate trained = train_surrogate(samples, quick_options());
  double spread = 0, err = 0;
  const auto fresh = samples_of(200, 99);
  double mean = 0;
  for (const auto& s : fresh) mean += s.l_m / fresh.size();
  for (const auto& s : fresh) {
    spread += std::abs(s.l_m - mean) / fresh.size();
    err += std::abs(trained.surrogate.predict(s.values) - s.l_m) / fresh.size();
  }
  // Unseen points: the mean absolute error is a small part of the function's own spread.
  EXPECT_LT(err, 0.1 * spread) << "MAE " << err << " m against a mean deviation of " << spread << " m";
  EXPECT_LT(err, 0.01);
}

TEST(Training, SameSeedSameNetworkBitForBit) {
  const auto samples = samples_of(60, 2, 0.01);
  TrainingOptions o = quick_options();
  o.max_epochs = 100;
  const auto a = train_surrogate(samples, o);
  const auto b = train_surrogate(samples, o);
  EXPECT_EQ(a.surrogate.weights().hidden, b.surrogate.weights().hidden);
  EXPECT_EQ(a.surrogate.weights().output, b.surrogate.weights().output);
  EXPECT_EQ(a.runs[a.chosen_run].validation_mse_curve, b.runs[b.chosen_run].validation_mse_curve);
  o.seed = 3;
  const auto c = train_surrogate(samples, o);
  // Another seed may choose another hidden size: Eigen compares only matrices of one size (the
  // sanitizer pass, with Eigen's assertions on, caught a comparison of two sizes).
  const auto& ha = a.surrogate.weights().hidden;
  const auto& hc = c.surrogate.weights().hidden;
  EXPECT_TRUE(ha.rows() != hc.rows() || ha.cols() != hc.cols() || ha != hc);
}

TEST(Training, EarlyStoppingStopsAndKeepsTheBestWeights) {
  // Few noisy samples and a large network: the validation error turns up and training stops.
  const auto samples = samples_of(24, 4, 0.3);
  TrainingOptions o;
  o.hidden_candidates = {18};
  o.restarts = 1;
  o.max_epochs = 20000;
  o.patience_epochs = 30;
  const auto trained = train_surrogate(samples, o);
  const TrainingRun& run = trained.runs[trained.chosen_run];
  EXPECT_TRUE(run.stopped_early);
  EXPECT_LT(run.epochs_run, o.max_epochs);
  EXPECT_EQ(run.epochs_run, run.best_epoch + o.patience_epochs);
  ASSERT_EQ(run.validation_mse_curve.size(), static_cast<std::size_t>(run.epochs_run));
  // The kept weights are the best epoch's: their validation error is the curve's minimum.
  const double curve_min = *std::min_element(run.validation_mse_curve.begin(), run.validation_mse_curve.end());
  if (run.best_epoch > 0) {
    EXPECT_EQ(run.best_validation_mse, curve_min);
    EXPECT_EQ(run.validation_mse_curve[run.best_epoch - 1], curve_min);
  }
  FannNetwork kept(run.weights);
  const auto inputs = table3_input_normalisation();
  const Normalisation out = trained.surrogate.output_normalisation();
  NormalisedData validation;
  for (std::size_t i : trained.split.validation) {
    std::array<double, kParameterCount> x{};
    for (std::size_t p = 0; p < kParameterCount; ++p) x[p] = inputs[p].to_normalised(samples[i].values[p]);
    validation.x.push_back(x);
    validation.y.push_back(out.to_normalised(samples[i].l_m));
  }
  EXPECT_DOUBLE_EQ(mean_squared_error(kept, validation), run.best_validation_mse);
}

TEST(Training, ChoosesHByValidationError) {
  const auto samples = samples_of(80, 5, 0.01);
  TrainingOptions o = quick_options();
  o.hidden_candidates = {6, 9, 12};
  o.max_epochs = 150;
  const auto trained = train_surrogate(samples, o);
  EXPECT_EQ(trained.runs.size(), 6u);
  for (const auto& run : trained.runs) {
    EXPECT_GE(run.best_validation_mse, trained.runs[trained.chosen_run].best_validation_mse);
  }
  EXPECT_EQ(trained.restarts.size(), 2u);
}

}  // namespace
}  // namespace shoal::ann_tuner
