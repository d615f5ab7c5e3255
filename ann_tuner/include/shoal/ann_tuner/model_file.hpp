#pragma once
// model.json: the trained surrogate, reloadable by `shoal-tuner predict`.
//   format "shoal-ann-surrogate", version 1
//   parameters             the ten scenario keys in eq. 19 order (must match Table 3's)
//   input_normalisation    {offset: [10], scale: [10]}   x_n = (x - offset) / scale
//   output_normalisation   {offset, scale}               l = offset + scale * y_n
//   network                {hidden_units, hidden_activation "logistic", hidden_steepness,
//                           output_activation "linear", output_steepness,
//                           hidden: h rows of 11 (10 inputs, then the bias), output: h + 1}
//   restarts               [{restart, validation_mse, network}] every restart of the chosen h
//   training               how it was trained (seed, rates, epochs, split, curves): metadata
// Reading is strict: a malformed file is refused with an InputError naming its line and field
// (a JSON pointer such as /network/hidden/3/10).
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shoal/ann_tuner/surrogate.hpp"
#include "shoal/ann_tuner/training.hpp"

namespace shoal::ann_tuner {

struct SurrogateModel {
  Surrogate surrogate;
  std::vector<Surrogate> restarts;
  nlohmann::json training;
};

// model.json's document; `metadata` is merged into "training".
nlohmann::ordered_json model_to_json(const TrainedSurrogate& trained, const nlohmann::json& metadata = {});
nlohmann::ordered_json network_to_json(const NetworkWeights& weights);
SurrogateModel read_model(const std::filesystem::path& file);
SurrogateModel parse_model(const std::string& text, const std::string& where);

// The 1-based line of every value of a JSON text, by JSON pointer ("" = the root); for error
// messages about a document nlohmann parsed. Assumes the text is valid JSON.
std::vector<std::pair<std::string, int>> json_value_lines(const std::string& text);

}  // namespace shoal::ann_tuner
