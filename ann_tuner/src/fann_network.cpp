#include "shoal/ann_tuner/fann_network.hpp"

#include <doublefann.h>

#include <stdexcept>
#include <string>

namespace shoal::ann_tuner {
namespace {

// FANN's neuron numbering for 10-h-1: inputs 0..9, input bias 10, hidden 11..10+h, hidden
// bias 11+h, output 12+h.
constexpr unsigned kInputBias = kParameterCount;
constexpr unsigned kFirstHidden = kParameterCount + 1;

// FANN prints its errors to stderr by default; ours are exceptions.
[[maybe_unused]] const bool kQuietFann = [] {
  fann_set_error_log(nullptr, nullptr);
  return true;
}();

}  // namespace

void FannNetwork::Deleter::operator()(struct ::fann* ann) const { fann_destroy(ann); }

void FannNetwork::check(const char* call) const {
  auto* error = reinterpret_cast<struct fann_error*>(ann_.get());
  if (fann_get_errno(error) != FANN_E_NO_ERROR) {
    const char* text = fann_get_errstr(error);
    throw std::runtime_error(std::string("FANN ") + call + " failed: " + (text ? text : "unknown error"));
  }
}

FannNetwork::FannNetwork(int hidden_units, const FannSettings& settings) : hidden_units_(hidden_units) {
  if (hidden_units < 1) throw std::invalid_argument("a network needs at least one hidden unit");
  ann_.reset(fann_create_standard(3, static_cast<unsigned>(kParameterCount), static_cast<unsigned>(hidden_units), 1u));
  if (!ann_) throw std::runtime_error("FANN fann_create_standard failed");
  fann_set_activation_function_hidden(ann_.get(), FANN_SIGMOID);
  fann_set_activation_steepness_hidden(ann_.get(), 0.5);
  fann_set_activation_function_output(ann_.get(), FANN_LINEAR);
  fann_set_activation_steepness_output(ann_.get(), 1.0);
  fann_set_training_algorithm(ann_.get(), FANN_TRAIN_INCREMENTAL);
  fann_set_train_error_function(ann_.get(), FANN_ERRORFUNC_LINEAR);
  fann_set_learning_rate(ann_.get(), static_cast<float>(settings.learning_rate));
  fann_set_learning_momentum(ann_.get(), static_cast<float>(settings.momentum));
  check("set-up");
}

FannNetwork::FannNetwork(const NetworkWeights& weights, const FannSettings& settings)
    : FannNetwork(weights.hidden_units(), settings) {
  fann_set_activation_steepness_hidden(ann_.get(), weights.hidden_steepness);
  fann_set_activation_steepness_output(ann_.get(), weights.output_steepness);
  std::vector<double> flat(weight_count());
  std::vector<fann_connection> connections(weight_count());
  fann_get_connection_array(ann_.get(), connections.data());
  const unsigned h = static_cast<unsigned>(hidden_units_);
  for (std::size_t c = 0; c < connections.size(); ++c) {
    const unsigned from = connections[c].from_neuron;
    const unsigned to = connections[c].to_neuron;
    if (to < kFirstHidden + h) {
      flat[c] = weights.hidden(to - kFirstHidden, from);
    } else {
      flat[c] = weights.output(from - kFirstHidden);
    }
  }
  set_weights(flat);
}

std::size_t FannNetwork::weight_count() const { return fann_get_total_connections(ann_.get()); }

std::vector<double> FannNetwork::weights() const {
  std::vector<fann_connection> connections(weight_count());
  fann_get_connection_array(ann_.get(), connections.data());
  std::vector<double> flat(connections.size());
  for (std::size_t c = 0; c < connections.size(); ++c) flat[c] = connections[c].weight;
  return flat;
}

void FannNetwork::set_weights(const std::vector<double>& flat) {
  if (flat.size() != weight_count()) throw std::invalid_argument("wrong number of weights");
  std::vector<fann_connection> connections(flat.size());
  fann_get_connection_array(ann_.get(), connections.data());
  for (std::size_t c = 0; c < connections.size(); ++c) connections[c].weight = flat[c];
  fann_set_weight_array(ann_.get(), connections.data(), static_cast<unsigned>(connections.size()));
  check("fann_set_weight_array");
}

NetworkWeights FannNetwork::export_weights() const {
  const unsigned h = static_cast<unsigned>(hidden_units_);
  NetworkWeights out;
  out.hidden = Eigen::MatrixXd::Zero(h, kParameterCount + 1);
  out.output = Eigen::VectorXd::Zero(h + 1);
  std::vector<fann_connection> connections(weight_count());
  fann_get_connection_array(ann_.get(), connections.data());
  for (const fann_connection& c : connections) {
    if (c.to_neuron < kFirstHidden + h) {
      out.hidden(c.to_neuron - kFirstHidden, c.from_neuron) = c.weight;
    } else {
      out.output(c.from_neuron - kFirstHidden) = c.weight;
    }
  }
  static_assert(kInputBias == kParameterCount, "the bias is the column after the inputs");
  out.hidden_steepness = fann_get_activation_steepness(ann_.get(), 1, 0);
  out.output_steepness = fann_get_activation_steepness(ann_.get(), 2, 0);
  return out;
}

double FannNetwork::run(const double* x_normalised) {
  fann_type* out = fann_run(ann_.get(), const_cast<fann_type*>(x_normalised));
  check("fann_run");
  return out[0];
}

void FannNetwork::train_step(const double* x_normalised, double y_normalised) {
  fann_type desired = y_normalised;
  fann_train(ann_.get(), const_cast<fann_type*>(x_normalised), &desired);
  check("fann_train");
}

double FannNetwork::learning_rate() const { return fann_get_learning_rate(ann_.get()); }

void FannNetwork::set_momentum(double momentum) {
  fann_set_learning_momentum(ann_.get(), static_cast<float>(momentum));
}

}  // namespace shoal::ann_tuner
