#include "shoal/ann_tuner/training.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace shoal::ann_tuner {
namespace {

// An independent stream per purpose, derived from the seed.
std::mt19937_64 stream(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)};
  return std::mt19937_64(sequence);
}

NormalisedData normalise(const std::vector<TrainingSample>& samples, const std::vector<std::size_t>& indices,
                         const std::array<Normalisation, kParameterCount>& inputs, const Normalisation& output) {
  NormalisedData data;
  for (std::size_t i : indices) {
    std::array<double, kParameterCount> x{};
    for (std::size_t p = 0; p < kParameterCount; ++p) x[p] = inputs[p].to_normalised(samples[i].values[p]);
    data.x.push_back(x);
    data.y.push_back(output.to_normalised(samples[i].l_m));
  }
  return data;
}

}  // namespace

DataSplit split_samples(std::size_t count, const TrainingOptions& options) {
  if (options.train_fraction <= 0 || options.validation_fraction <= 0 ||
      options.train_fraction + options.validation_fraction > 1.0) {
    throw std::invalid_argument("train and validation fractions must be > 0 and sum to <= 1");
  }
  std::vector<std::size_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  auto rng = stream(options.seed, 1);
  std::shuffle(order.begin(), order.end(), rng);
  const std::size_t validation = std::max<std::size_t>(1, std::lround(options.validation_fraction * count));
  const std::size_t train = std::min(count - validation, std::max<std::size_t>(1, std::lround(options.train_fraction * count)));
  DataSplit split;
  split.train.assign(order.begin(), order.begin() + train);
  split.validation.assign(order.begin() + train, order.begin() + train + validation);
  split.test.assign(order.begin() + train + validation, order.end());
  for (auto* part : {&split.train, &split.validation, &split.test}) std::sort(part->begin(), part->end());
  return split;
}

std::vector<double> random_weights(std::size_t count, double range, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-range, range);
  std::vector<double> weights(count);
  for (double& w : weights) w = uniform(rng);
  return weights;
}

double mean_squared_error(FannNetwork& network, const NormalisedData& data) {
  double sum = 0.0;
  for (std::size_t i = 0; i < data.x.size(); ++i) {
    const double e = network.run(data.x[i].data()) - data.y[i];
    sum += e * e;
  }
  return data.x.empty() ? 0.0 : sum / static_cast<double>(data.x.size());
}

TrainingRun train_network(FannNetwork& network, const NormalisedData& train, const NormalisedData& validation,
                          const TrainingOptions& options, std::mt19937_64& rng) {
  if (train.x.empty() || validation.x.empty()) throw std::invalid_argument("training needs training and validation data");
  TrainingRun run;
  run.hidden_units = network.hidden_units();
  std::vector<double> best = network.weights();
  run.best_validation_mse = mean_squared_error(network, validation);
  run.train_mse_at_best = mean_squared_error(network, train);
  std::vector<std::size_t> order(train.x.size());
  std::iota(order.begin(), order.end(), 0);
  int since_best = 0;
  for (int epoch = 1; epoch <= options.max_epochs; ++epoch) {
    // One epoch: every training pattern once, in a fresh seeded order (incremental training).
    std::shuffle(order.begin(), order.end(), rng);
    for (std::size_t i : order) network.train_step(train.x[i].data(), train.y[i]);
    const double train_mse = mean_squared_error(network, train);
    const double validation_mse = mean_squared_error(network, validation);
    if (!std::isfinite(train_mse) || !std::isfinite(validation_mse)) break;  // diverged: keep the best
    run.train_mse_curve.push_back(train_mse);
    run.validation_mse_curve.push_back(validation_mse);
    run.epochs_run = epoch;
    if (validation_mse < run.best_validation_mse) {
      run.best_validation_mse = validation_mse;
      run.train_mse_at_best = train_mse;
      run.best_epoch = epoch;
      best = network.weights();
      since_best = 0;
    } else if (++since_best >= options.patience_epochs) {
      run.stopped_early = true;
      break;
    }
  }
  network.set_weights(best);
  run.weights = network.export_weights();
  return run;
}

TrainedSurrogate train_surrogate(const std::vector<TrainingSample>& samples, const TrainingOptions& options) {
  if (samples.size() < 4) throw std::invalid_argument("training needs at least 4 samples with l");
  if (options.hidden_candidates.empty() || options.restarts < 1) throw std::invalid_argument("nothing to train");
  const DataSplit split = split_samples(samples.size(), options);
  const auto inputs = table3_input_normalisation();
  // The output z-scored over the training subset.
  double mean = 0.0;
  for (std::size_t i : split.train) mean += samples[i].l_m;
  mean /= static_cast<double>(split.train.size());
  double var = 0.0;
  for (std::size_t i : split.train) var += (samples[i].l_m - mean) * (samples[i].l_m - mean);
  var /= static_cast<double>(split.train.size());
  const Normalisation output{mean, var > 1e-24 ? std::sqrt(var) : 1.0};
  const NormalisedData train = normalise(samples, split.train, inputs, output);
  const NormalisedData validation = normalise(samples, split.validation, inputs, output);

  std::vector<TrainingRun> runs;
  for (std::size_t c = 0; c < options.hidden_candidates.size(); ++c) {
    const int h = options.hidden_candidates[c];
    for (int r = 0; r < options.restarts; ++r) {
      auto rng = stream(options.seed, 2 + static_cast<std::uint64_t>(h), static_cast<std::uint64_t>(r));
      FannNetwork network(h, options.fann);
      network.set_weights(random_weights(network.weight_count(), options.initial_weight_range, rng));
      TrainingRun run = train_network(network, train, validation, options, rng);
      run.restart = r;
      runs.push_back(std::move(run));
    }
  }
  // h and restart by validation error; ties to the smaller h, then the earlier restart.
  std::size_t chosen = 0;
  for (std::size_t i = 1; i < runs.size(); ++i) {
    if (runs[i].best_validation_mse < runs[chosen].best_validation_mse) chosen = i;
  }
  std::vector<Surrogate> restarts;
  for (const TrainingRun& run : runs) {
    if (run.hidden_units == runs[chosen].hidden_units) restarts.emplace_back(run.weights, inputs, output);
  }
  TrainedSurrogate result{Surrogate(runs[chosen].weights, inputs, output), std::move(restarts), std::move(runs), chosen,
                          split, {}, options};
  const std::vector<std::size_t>* parts[3] = {&split.train, &split.validation, &split.test};
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i : *parts[k]) result.split_design_indices[k].push_back(samples[i].design_index);
  }
  return result;
}

}  // namespace shoal::ann_tuner
