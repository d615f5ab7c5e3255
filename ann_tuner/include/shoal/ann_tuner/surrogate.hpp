#pragma once
// The paper's surrogate (Section 3): a 10-h-1 perceptron, h logistic hidden units and one
// linear output, on normalised inputs and output. `NetworkWeights` holds the weights in the
// form FANN computes with; `Surrogate` evaluates them with Eigen (the exhaustive search's
// kernel) and equals FANN's fann_run to 1e-12 (tests/unit/ann_tuner/surrogate_test.cpp).
//
// FANN's forward pass, reproduced: a hidden unit's sum s = Σ w_i x_i + w_bias is multiplied by
// the steepness (0.5), clamped to ±150/steepness, and passed through 1/(1 + exp(-2 s)) — with
// steepness 0.5 that is the logistic 1/(1 + e^-sum). The output is steepness (1) × its sum,
// clamped the same way to ±150/steepness (normalised units: never reached by a sane network).
#include <array>
#include <vector>

#include <Eigen/Core>

#include "shoal/ann_tuner/parameter_space.hpp"

namespace shoal::ann_tuner {

// x_normalised = (x - offset) / scale; scale > 0.
struct Normalisation {
  double offset = 0.0;
  double scale = 1.0;
  double to_normalised(double x) const { return (x - offset) / scale; }
  double from_normalised(double y) const { return offset + scale * y; }
};

struct NetworkWeights {
  // hidden(j, i): input i -> hidden unit j; column kParameterCount is unit j's bias.
  Eigen::MatrixXd hidden;  // h x (kParameterCount + 1)
  // output(j): hidden unit j -> the output; entry h is the output's bias.
  Eigen::VectorXd output;  // h + 1
  double hidden_steepness = 0.5;
  double output_steepness = 1.0;
  int hidden_units() const { return static_cast<int>(hidden.rows()); }
};

// Table 3's range onto [-1, 1], per parameter: the inputs' normalisation.
std::array<Normalisation, kParameterCount> table3_input_normalisation();

class Surrogate {
 public:
  Surrogate(NetworkWeights weights, std::array<Normalisation, kParameterCount> inputs, Normalisation output);

  // l [m] for a parameter vector in scenario units.
  double predict(const ParameterVector& values) const;
  // The network on normalised inputs; the normalised output.
  double run_normalised(const Eigen::Ref<const Eigen::VectorXd>& x_normalised) const;
  // l [m] for each row of `values` (n x kParameterCount, scenario units).
  Eigen::VectorXd predict_rows(const Eigen::MatrixXd& values) const;

  const NetworkWeights& weights() const { return weights_; }
  const std::array<Normalisation, kParameterCount>& input_normalisation() const { return inputs_; }
  const Normalisation& output_normalisation() const { return output_; }

  // The hidden units' activations for a block of normalised pre-activation sums (h x n, in
  // place): steepness, FANN's clamp, logistic. Shared by every evaluation path.
  void activate_hidden(Eigen::ArrayXXd& sums) const;
  // The output: FANN clamps steepness x sum to ±150/steepness there too.
  double clamp_output(double steepness_times_sum) const;

 private:
  NetworkWeights weights_;
  std::array<Normalisation, kParameterCount> inputs_;
  Normalisation output_;
};

}  // namespace shoal::ann_tuner
