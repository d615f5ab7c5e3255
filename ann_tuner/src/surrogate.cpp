#include "shoal/ann_tuner/surrogate.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>

namespace shoal::ann_tuner {

std::array<Normalisation, kParameterCount> table3_input_normalisation() {
  std::array<Normalisation, kParameterCount> inputs{};
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    const Parameter& parameter = parameters()[p];
    inputs[p] = {0.5 * (parameter.min() + parameter.max()), 0.5 * (parameter.max() - parameter.min())};
  }
  return inputs;
}

Surrogate::Surrogate(NetworkWeights weights, std::array<Normalisation, kParameterCount> inputs, Normalisation output)
    : weights_(std::move(weights)), inputs_(inputs), output_(output) {
  if (weights_.hidden.cols() != static_cast<Eigen::Index>(kParameterCount + 1) ||
      weights_.output.size() != weights_.hidden.rows() + 1 || weights_.hidden.rows() < 1) {
    throw std::invalid_argument("network weights of the wrong shape");
  }
}

void Surrogate::activate_hidden(Eigen::ArrayXXd& sums) const {
  // fann_run: sum *= steepness; clamp to ±150/steepness; value = 1/(1 + exp(-2 sum)).
  const double steepness = weights_.hidden_steepness;
  const double max_sum = 150.0 / steepness;
  sums = (sums * steepness).max(-max_sum).min(max_sum);
  sums = 1.0 / (1.0 + (-2.0 * sums).exp());
}

double Surrogate::clamp_output(double steepness_times_sum) const {
  const double max_sum = 150.0 / weights_.output_steepness;
  return std::clamp(steepness_times_sum, -max_sum, max_sum);
}

double Surrogate::run_normalised(const Eigen::Ref<const Eigen::VectorXd>& x_normalised) const {
  assert(x_normalised.size() == static_cast<Eigen::Index>(kParameterCount));
  const Eigen::Index h = weights_.hidden.rows();
  Eigen::ArrayXXd sums = (weights_.hidden.leftCols(kParameterCount) * x_normalised +
                          weights_.hidden.col(kParameterCount))
                             .array();
  activate_hidden(sums);
  const double sum = weights_.output.head(h).dot(sums.matrix().col(0)) + weights_.output(h);
  return clamp_output(weights_.output_steepness * sum);
}

double Surrogate::predict(const ParameterVector& values) const {
  Eigen::VectorXd x(kParameterCount);
  for (std::size_t p = 0; p < kParameterCount; ++p) x(p) = inputs_[p].to_normalised(values[p]);
  return output_.from_normalised(run_normalised(x));
}

Eigen::VectorXd Surrogate::predict_rows(const Eigen::MatrixXd& values) const {
  assert(values.cols() == static_cast<Eigen::Index>(kParameterCount));
  const Eigen::Index h = weights_.hidden.rows();
  Eigen::MatrixXd x(kParameterCount, values.rows());
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    x.row(p) = (values.col(p).array() - inputs_[p].offset) / inputs_[p].scale;
  }
  Eigen::ArrayXXd sums = ((weights_.hidden.leftCols(kParameterCount) * x).colwise() +
                          weights_.hidden.col(kParameterCount))
                             .array();
  activate_hidden(sums);
  const Eigen::VectorXd y = (weights_.output.head(h).transpose() * sums.matrix()).transpose().array() + weights_.output(h);
  return (output_.offset + output_.scale * (weights_.output_steepness * y).array().unaryExpr([this](double v) {
            return clamp_output(v);
          })).matrix();
}

}  // namespace shoal::ann_tuner
