#pragma once
// Training the surrogate as the paper did (Section 3): back-propagation with momentum, one
// pattern at a time, a training / validation / test split, early stopping on the validation
// error with the best weights kept, five restarts from random weights (one after another),
// and h chosen from {6, 9, 12, 15, 18} by validation error. Inputs are Table 3's ranges on
// [-1, 1]; the output is z-scored over the training subset. Every random choice (split,
// initial weights, pattern order) comes from std::mt19937_64 streams derived from the seed,
// so the same samples and seed give the same network, bit for bit.
#include <cstdint>
#include <random>
#include <vector>

#include "shoal/ann_tuner/fann_network.hpp"
#include "shoal/ann_tuner/surrogate.hpp"

namespace shoal::ann_tuner {

struct TrainingSample {
  ParameterVector values{};
  double l_m = 0.0;  // [m] the target
  std::size_t design_index = 0;
};

struct TrainingOptions {
  std::vector<int> hidden_candidates{6, 9, 12, 15, 18};
  int restarts = 5;                  // >= 1
  FannSettings fann;                 // learning rate 0.08, momentum 0.71
  int max_epochs = 3000;             // >= 1
  int patience_epochs = 100;         // stop after this many epochs without a new best validation error
  double initial_weight_range = 0.5; // initial weights uniform in [-range, range]
  double train_fraction = 0.70;      // of the samples; the validation fraction below, the rest test
  double validation_fraction = 0.15;
  std::uint64_t seed = 1;
};

// Indices into the samples.
struct DataSplit {
  std::vector<std::size_t> train, validation, test;
};

// A normalised dataset for one training.
struct NormalisedData {
  std::vector<std::array<double, kParameterCount>> x;
  std::vector<double> y;
};

struct TrainingRun {
  int hidden_units = 0;
  int restart = 0;
  int best_epoch = 0;          // the epoch whose weights were kept (1-based; 0 = the initial weights)
  int epochs_run = 0;
  bool stopped_early = false;  // stopped by patience before max_epochs
  double best_validation_mse = 0.0;  // normalised units
  double train_mse_at_best = 0.0;
  std::vector<double> train_mse_curve, validation_mse_curve;  // per epoch, normalised units
  NetworkWeights weights;      // at best_epoch
};

struct TrainedSurrogate {
  Surrogate surrogate;                   // the chosen network
  std::vector<Surrogate> restarts;       // every restart of the chosen h (the chosen one included)
  std::vector<TrainingRun> runs;         // every (h, restart), curves and weights included
  std::size_t chosen_run = 0;            // index into runs
  DataSplit split;                       // indices into the samples
  std::vector<std::size_t> split_design_indices[3];  // train, validation, test: design indices
  TrainingOptions options;
};

DataSplit split_samples(std::size_t count, const TrainingOptions& options);

// Initial weights uniform in [-range, range] from rng, in FANN's connection order.
std::vector<double> random_weights(std::size_t count, double range, std::mt19937_64& rng);

// One training of `network` from its current weights; returns the best-validation weights.
TrainingRun train_network(FannNetwork& network, const NormalisedData& train, const NormalisedData& validation,
                          const TrainingOptions& options, std::mt19937_64& rng);

// The whole selection: every h, every restart. @pre at least 4 samples.
TrainedSurrogate train_surrogate(const std::vector<TrainingSample>& samples, const TrainingOptions& options);

// Mean squared error of a network on normalised data (fann_run).
double mean_squared_error(FannNetwork& network, const NormalisedData& data);

}  // namespace shoal::ann_tuner
