#pragma once
// A FANN network (libdoublefann) owned by RAII, set up as the paper's: 10 inputs, h logistic
// hidden units (FANN_SIGMOID, steepness 0.5 = the logistic), one linear output (steepness 1),
// back-propagation with momentum one pattern at a time (FANN_TRAIN_INCREMENTAL), learning
// rate 0.08, momentum 0.71, the linear error function (FANN's default is tanh). The weights
// come from the caller (a seeded generator), never from FANN's rand().
//
// FANN stores the learning rate and momentum as float: 0.08 is used as 0.0799999982...
// FANN also clips a sigmoid unit's value to [0.01, 0.99] in its derivative, so its gradient is
// the true one only while every hidden unit is inside that range.
#include <memory>
#include <vector>

#include "shoal/ann_tuner/surrogate.hpp"

struct fann;  // <doublefann.h>, kept out of this header

namespace shoal::ann_tuner {

struct FannSettings {
  double learning_rate = 0.08;  // [1] > 0
  double momentum = 0.71;       // [1] >= 0
};

class FannNetwork {
 public:
  FannNetwork(int hidden_units, const FannSettings& settings = {});
  // A network with these weights and steepnesses (for reloading a model).
  explicit FannNetwork(const NetworkWeights& weights, const FannSettings& settings = {});
  FannNetwork(FannNetwork&&) noexcept = default;
  FannNetwork& operator=(FannNetwork&&) noexcept = default;

  int hidden_units() const { return hidden_units_; }
  std::size_t weight_count() const;
  // Every weight in FANN's connection order (hidden units' inputs then bias, then the output's).
  std::vector<double> weights() const;
  void set_weights(const std::vector<double>& weights);
  NetworkWeights export_weights() const;

  // fann_run on a normalised input of kParameterCount values; the normalised output.
  double run(const double* x_normalised);
  // One incremental back-propagation step on one pattern (fann_train).
  void train_step(const double* x_normalised, double y_normalised);
  // FANN's learning rate as it uses it (a float).
  double learning_rate() const;
  void set_momentum(double momentum);

 private:
  struct Deleter {
    void operator()(struct ::fann* ann) const;
  };
  void check(const char* call) const;
  std::unique_ptr<struct ::fann, Deleter> ann_;
  int hidden_units_;
};

}  // namespace shoal::ann_tuner
