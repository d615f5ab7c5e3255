// The FANN wrapper and the Eigen evaluator: one incremental step at momentum 0 is -eta grad E
// (E = (y - t)^2 / 2, the gradient from central differences), fann_run equals the Eigen
// surrogate to 1e-12, and weights survive an export and a reload.
#include <gtest/gtest.h>

#include <random>

#include "shoal/ann_tuner/fann_network.hpp"
#include "shoal/ann_tuner/training.hpp"

namespace shoal::ann_tuner {
namespace {

std::array<double, kParameterCount> random_input(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::array<double, kParameterCount> x{};
  for (double& v : x) v = u(rng);
  return x;
}

TEST(FannNetwork, OneIncrementalStepAtMomentumZeroIsMinusEtaTimesTheGradient) {
  std::mt19937_64 rng(7);
  FannNetwork network(6, {0.08, 0.0});
  // Small weights keep every hidden unit inside (0.01, 0.99), where FANN's derivative is exact.
  const std::vector<double> w0 = random_weights(network.weight_count(), 0.3, rng);
  network.set_weights(w0);
  const auto x = random_input(rng);
  const double target = 0.7;
  const auto error = [&](const std::vector<double>& w) {
    FannNetwork probe(6, {0.08, 0.0});
    probe.set_weights(w);
    const double e = probe.run(x.data()) - target;
    return 0.5 * e * e;
  };
  std::vector<double> gradient(w0.size());
  for (std::size_t i = 0; i < w0.size(); ++i) {
    const double h = 1e-6;
    std::vector<double> plus = w0, minus = w0;
    plus[i] += h;
    minus[i] -= h;
    gradient[i] = (error(plus) - error(minus)) / (2 * h);
  }
  network.train_step(x.data(), target);
  const std::vector<double> w1 = network.weights();
  const double eta = network.learning_rate();
  EXPECT_NEAR(eta, 0.08, 1e-8);  // FANN keeps it as a float
  double max_gradient = 0;
  for (double g : gradient) max_gradient = std::max(max_gradient, std::abs(g));
  ASSERT_GT(max_gradient, 1e-3);  // the step is not trivially zero
  for (std::size_t i = 0; i < w0.size(); ++i) {
    const double step = w1[i] - w0[i];
    const double expected = -eta * gradient[i];
    EXPECT_NEAR(step, expected, 1e-6 * std::max(std::abs(expected), 1e-3 * eta * max_gradient)) << "weight " << i;
  }
}

TEST(FannNetwork, MomentumCarriesThePreviousStep) {
  std::mt19937_64 rng(3);
  FannNetwork with(6, {0.08, 0.71});
  FannNetwork without(6, {0.08, 0.0});
  const auto w0 = random_weights(with.weight_count(), 0.3, rng);
  with.set_weights(w0);
  without.set_weights(w0);
  const auto x = random_input(rng);
  with.train_step(x.data(), 0.5);
  without.train_step(x.data(), 0.5);
  EXPECT_EQ(with.weights(), without.weights());  // no previous step yet
  with.train_step(x.data(), 0.5);
  without.train_step(x.data(), 0.5);
  EXPECT_NE(with.weights(), without.weights());
}

TEST(Surrogate, EigenEvaluationEqualsFannRunTo1e12) {
  std::mt19937_64 rng(11);
  for (int h : {1, 6, 15}) {
    for (double range : {0.5, 5.0, 400.0}) {  // 400: sums far beyond FANN's clamp
      FannNetwork network(h);
      network.set_weights(random_weights(network.weight_count(), range, rng));
      const Surrogate surrogate(network.export_weights(), table3_input_normalisation(), {0.0, 1.0});
      for (int k = 0; k < 50; ++k) {
        const auto x = random_input(rng);
        Eigen::VectorXd xe(kParameterCount);
        for (std::size_t p = 0; p < kParameterCount; ++p) xe(p) = x[p];
        const double fann = network.run(x.data());
        EXPECT_NEAR(surrogate.run_normalised(xe), fann, 1e-12 * std::max(1.0, std::abs(fann))) << "h " << h << " range " << range;
      }
    }
  }
}

TEST(FannNetwork, WeightsSurviveExportAndReload) {
  std::mt19937_64 rng(5);
  FannNetwork network(9);
  network.set_weights(random_weights(network.weight_count(), 1.0, rng));
  FannNetwork reloaded(network.export_weights());
  EXPECT_EQ(reloaded.weights(), network.weights());
  const auto x = random_input(rng);
  EXPECT_EQ(reloaded.run(x.data()), network.run(x.data()));
}

}  // namespace
}  // namespace shoal::ann_tuner
