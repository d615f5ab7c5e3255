#include "shoal/ann_tuner/model_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "shoal/ann_tuner/input_error.hpp"

namespace shoal::ann_tuner {
namespace {

constexpr const char* kFormat = "shoal-ann-surrogate";
constexpr int kVersion = 1;

// A small scanner that walks valid JSON text and records each value's pointer and line.
class LineScanner {
 public:
  explicit LineScanner(const std::string& text) : text_(text) {}
  std::vector<std::pair<std::string, int>> run() {
    skip();
    value("");
    return lines_;
  }

 private:
  void skip() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string string_token() {
    std::string out;
    ++pos_;  // opening quote
    while (pos_ < text_.size() && text_[pos_] != '"') {
      if (text_[pos_] == '\\' && pos_ + 1 < text_.size()) ++pos_;
      out += text_[pos_++];
    }
    ++pos_;
    return out;
  }
  static std::string escape(const std::string& key) {
    std::string out;
    for (char c : key) {
      if (c == '~') out += "~0";
      else if (c == '/') out += "~1";
      else out += c;
    }
    return out;
  }
  void value(const std::string& pointer) {
    skip();
    if (pos_ >= text_.size()) return;
    lines_.emplace_back(pointer, line_);
    const char c = text_[pos_];
    if (c == '{') {
      ++pos_;
      skip();
      while (pos_ < text_.size() && text_[pos_] != '}') {
        const std::string key = string_token();
        skip();
        ++pos_;  // ':'
        value(pointer + "/" + escape(key));
        skip();
        if (pos_ < text_.size() && text_[pos_] == ',') ++pos_;
        skip();
      }
      ++pos_;
    } else if (c == '[') {
      ++pos_;
      skip();
      for (int i = 0; pos_ < text_.size() && text_[pos_] != ']'; ++i) {
        value(pointer + "/" + std::to_string(i));
        skip();
        if (pos_ < text_.size() && text_[pos_] == ',') ++pos_;
        skip();
      }
      ++pos_;
    } else if (c == '"') {
      string_token();
    } else {
      while (pos_ < text_.size() && !std::strchr(",]} \t\r\n", text_[pos_])) ++pos_;
    }
  }
  const std::string& text_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::vector<std::pair<std::string, int>> lines_;
};

// Field checks that name the value's line.
class ModelReader {
 public:
  ModelReader(const std::string& text, const std::string& where) : where_(where) {
    try {
      root_ = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      int line = 1;
      for (std::size_t i = 0; i < std::min<std::size_t>(e.byte, text.size()); ++i) line += text[i] == '\n';
      throw InputError(where + ":" + std::to_string(line) + ": not valid JSON (" + e.what() + ")");
    }
    lines_ = json_value_lines(text);
  }

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    // The line of the value, else of its nearest parent that exists.
    int line = 1;
    for (std::string p = pointer;; p = p.substr(0, p.rfind('/'))) {
      const auto it = std::find_if(lines_.begin(), lines_.end(), [&](const auto& e) { return e.first == p; });
      if (it != lines_.end()) {
        line = it->second;
        break;
      }
      if (p.empty()) break;
    }
    throw InputError(where_ + ":" + std::to_string(line) + ": field " + (pointer.empty() ? "/" : pointer) + ": " + what);
  }

  const nlohmann::json& at(const std::string& pointer) const {
    const nlohmann::json::json_pointer ptr(pointer);
    if (!root_.contains(ptr)) fail(pointer, "is missing");
    return root_.at(ptr);
  }
  double number(const std::string& pointer) const {
    const nlohmann::json& v = at(pointer);
    if (!v.is_number()) fail(pointer, std::string("must be a number, got ") + v.type_name());
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(pointer, "must be finite");
    return x;
  }
  double positive(const std::string& pointer) const {
    const double x = number(pointer);
    if (!(x > 0)) fail(pointer, "must be > 0, got " + exact_decimal(x));
    return x;
  }
  const nlohmann::json& array(const std::string& pointer, std::size_t size) const {
    const nlohmann::json& v = at(pointer);
    if (!v.is_array()) fail(pointer, std::string("must be an array, got ") + v.type_name());
    if (v.size() != size) fail(pointer, "has " + std::to_string(v.size()) + " entries, expected " + std::to_string(size));
    return v;
  }
  std::string text(const std::string& pointer) const {
    const nlohmann::json& v = at(pointer);
    if (!v.is_string()) fail(pointer, std::string("must be a string, got ") + v.type_name());
    return v.get<std::string>();
  }

  NetworkWeights network(const std::string& base) const {
    const nlohmann::json& h_value = at(base + "/hidden_units");
    if (!h_value.is_number_integer() || h_value.get<long long>() < 1 || h_value.get<long long>() > 10000) {
      fail(base + "/hidden_units", "must be an integer in [1, 10000]");
    }
    const auto h = static_cast<std::size_t>(h_value.get<long long>());
    if (text(base + "/hidden_activation") != "logistic") fail(base + "/hidden_activation", "must be \"logistic\"");
    if (text(base + "/output_activation") != "linear") fail(base + "/output_activation", "must be \"linear\"");
    NetworkWeights w;
    w.hidden_steepness = positive(base + "/hidden_steepness");
    w.output_steepness = positive(base + "/output_steepness");
    w.hidden.resize(static_cast<Eigen::Index>(h), kParameterCount + 1);
    array(base + "/hidden", h);
    for (std::size_t j = 0; j < h; ++j) {
      const std::string row = base + "/hidden/" + std::to_string(j);
      array(row, kParameterCount + 1);
      for (std::size_t i = 0; i <= kParameterCount; ++i) w.hidden(j, i) = number(row + "/" + std::to_string(i));
    }
    array(base + "/output", h + 1);
    w.output.resize(static_cast<Eigen::Index>(h + 1));
    for (std::size_t j = 0; j <= h; ++j) w.output(j) = number(base + "/output/" + std::to_string(j));
    return w;
  }

  SurrogateModel model() const {
    if (!root_.is_object()) fail("", "must be a JSON object");
    if (text("/format") != kFormat) fail("/format", std::string("must be \"") + kFormat + "\"");
    const nlohmann::json& version = at("/version");
    if (!version.is_number_integer() || version.get<long long>() != kVersion) {
      fail("/version", "must be " + std::to_string(kVersion));
    }
    array("/parameters", kParameterCount);
    for (std::size_t p = 0; p < kParameterCount; ++p) {
      const std::string pointer = "/parameters/" + std::to_string(p);
      if (text(pointer) != parameters()[p].key) {
        fail(pointer, "must be \"" + std::string(parameters()[p].key) + "\" (eq. 19 order)");
      }
    }
    std::array<Normalisation, kParameterCount> inputs{};
    array("/input_normalisation/offset", kParameterCount);
    array("/input_normalisation/scale", kParameterCount);
    for (std::size_t p = 0; p < kParameterCount; ++p) {
      inputs[p].offset = number("/input_normalisation/offset/" + std::to_string(p));
      inputs[p].scale = positive("/input_normalisation/scale/" + std::to_string(p));
    }
    const Normalisation output{number("/output_normalisation/offset"), positive("/output_normalisation/scale")};
    SurrogateModel model{Surrogate(network("/network"), inputs, output), {}, nlohmann::json::object()};
    if (root_.contains("restarts")) {
      const nlohmann::json& restarts = at("/restarts");
      if (!restarts.is_array()) fail("/restarts", "must be an array");
      for (std::size_t r = 0; r < restarts.size(); ++r) {
        model.restarts.emplace_back(network("/restarts/" + std::to_string(r) + "/network"), inputs, output);
      }
    }
    if (root_.contains("training")) model.training = root_["training"];
    return model;
  }

 private:
  std::string where_;
  nlohmann::json root_;
  std::vector<std::pair<std::string, int>> lines_;
};

}  // namespace

std::vector<std::pair<std::string, int>> json_value_lines(const std::string& text) { return LineScanner(text).run(); }

nlohmann::ordered_json network_to_json(const NetworkWeights& weights) {
  nlohmann::ordered_json network;
  network["hidden_units"] = weights.hidden_units();
  network["hidden_activation"] = "logistic";
  network["hidden_steepness"] = weights.hidden_steepness;
  network["output_activation"] = "linear";
  network["output_steepness"] = weights.output_steepness;
  network["hidden"] = nlohmann::ordered_json::array();
  for (Eigen::Index j = 0; j < weights.hidden.rows(); ++j) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index i = 0; i < weights.hidden.cols(); ++i) row.push_back(weights.hidden(j, i));
    network["hidden"].push_back(row);
  }
  network["output"] = nlohmann::ordered_json::array();
  for (Eigen::Index j = 0; j < weights.output.size(); ++j) network["output"].push_back(weights.output(j));
  return network;
}

nlohmann::ordered_json model_to_json(const TrainedSurrogate& trained, const nlohmann::json& metadata) {
  const Surrogate& s = trained.surrogate;
  nlohmann::ordered_json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  doc["parameters"] = nlohmann::ordered_json::array();
  for (const Parameter& p : parameters()) doc["parameters"].push_back(p.key);
  doc["input_normalisation"]["offset"] = nlohmann::ordered_json::array();
  doc["input_normalisation"]["scale"] = nlohmann::ordered_json::array();
  for (const Normalisation& n : s.input_normalisation()) {
    doc["input_normalisation"]["offset"].push_back(n.offset);
    doc["input_normalisation"]["scale"].push_back(n.scale);
  }
  doc["output_normalisation"] = {{"offset", s.output_normalisation().offset}, {"scale", s.output_normalisation().scale}};
  doc["network"] = network_to_json(s.weights());
  const TrainingRun& chosen = trained.runs[trained.chosen_run];
  doc["restarts"] = nlohmann::ordered_json::array();
  nlohmann::ordered_json selection = nlohmann::ordered_json::array();
  for (const TrainingRun& run : trained.runs) {
    selection.push_back({{"hidden_units", run.hidden_units},
                         {"restart", run.restart},
                         {"best_validation_mse", run.best_validation_mse},
                         {"train_mse_at_best", run.train_mse_at_best},
                         {"best_epoch", run.best_epoch},
                         {"epochs_run", run.epochs_run},
                         {"stopped_early", run.stopped_early}});
    if (run.hidden_units == chosen.hidden_units) {
      doc["restarts"].push_back({{"restart", run.restart},
                                 {"validation_mse", run.best_validation_mse},
                                 {"network", network_to_json(run.weights)}});
    }
  }
  const TrainingOptions& o = trained.options;
  nlohmann::ordered_json training;
  training["seed"] = o.seed;
  training["algorithm"] = "FANN_TRAIN_INCREMENTAL (back-propagation with momentum), FANN_ERRORFUNC_LINEAR";
  training["learning_rate"] = o.fann.learning_rate;
  training["momentum"] = o.fann.momentum;
  training["max_epochs"] = o.max_epochs;
  training["patience_epochs"] = o.patience_epochs;
  training["initial_weight_range"] = o.initial_weight_range;
  training["hidden_units"] = chosen.hidden_units;
  training["restart"] = chosen.restart;
  training["epochs"] = chosen.best_epoch;
  training["epochs_run"] = chosen.epochs_run;
  training["validation_mse"] = chosen.best_validation_mse;
  training["validation_mse_m2"] = chosen.best_validation_mse * std::pow(s.output_normalisation().scale, 2);
  training["selection"] = selection;
  training["split_design_indices"] = {{"train", trained.split_design_indices[0]},
                                      {"validation", trained.split_design_indices[1]},
                                      {"test", trained.split_design_indices[2]}};
  training["curve"] = {{"train_mse", chosen.train_mse_curve}, {"validation_mse", chosen.validation_mse_curve}};
  for (const auto& [key, value] : metadata.items()) training[key] = value;
  doc["training"] = training;
  return doc;
}

SurrogateModel parse_model(const std::string& text, const std::string& where) { return ModelReader(text, where).model(); }

SurrogateModel read_model(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_model(buffer.str(), file.string());
}

}  // namespace shoal::ann_tuner
