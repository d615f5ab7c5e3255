// shoal-tuner: the paper's parameter optimisation tools on the command line (issue 12). A
// thin shell over shoal_ann_tuner_lib; `shoal tune SCENARIO` runs the whole pipeline.
//
//   shoal-tuner design [--size 80] [--seed 1] [-o design.csv]
//   shoal-tuner train --dataset dataset.csv [-o model.json] [--seed 1] [--hidden 6,9,12,15,18]
//   shoal-tuner predict --model model.json [--l-opt M]     vectors as JSON on stdin
//   shoal-tuner search --model model.json [--l-opt 2.6] [--threads N] [--top K]
//   shoal-tuner sensitivity --model model.json [--samples N] [--seed 1]
//   shoal-tuner optimise --model model.json [--l-opt 2.6] [--budget 2000]
//
// Exit codes: 0 done; 2 a bad command line or a malformed input (the message names the file,
// line and field); 1 anything else.
#include <CLI/CLI.hpp>

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "shoal/ann_tuner/dataset.hpp"
#include "shoal/ann_tuner/design.hpp"
#include "shoal/ann_tuner/grid_search.hpp"
#include "shoal/ann_tuner/input_error.hpp"
#include "shoal/ann_tuner/model_file.hpp"
#include "shoal/ann_tuner/optimisation.hpp"
#include "shoal/ann_tuner/sensitivity.hpp"
#include "shoal/ann_tuner/tuning.hpp"

namespace at = shoal::ann_tuner;

namespace {

// Reads parameter vectors from a stream: a JSON array of objects, or one object per line.
std::vector<at::ParameterVector> read_vectors(std::istream& in) {
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<at::ParameterVector> out;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '[') {
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw at::InputError(std::string("stdin: not valid JSON (") + e.what() + ")");
    }
    for (std::size_t i = 0; i < doc.size(); ++i) {
      out.push_back(at::parameter_vector_from_json(doc[i], "stdin element " + std::to_string(i)));
    }
    return out;
  }
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json object;
    try {
      object = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      throw at::InputError("stdin line " + std::to_string(number) + ": not valid JSON (" + e.what() + ")");
    }
    out.push_back(at::parameter_vector_from_json(object, "stdin line " + std::to_string(number)));
  }
  return out;
}

std::vector<int> parse_hidden(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      out.push_back(std::stoi(item));
    } catch (const std::exception&) {
      throw at::InputError("--hidden: \"" + item + "\" is not an integer");
    }
    if (out.back() < 1) throw at::InputError("--hidden: every candidate must be >= 1");
  }
  if (out.empty()) throw at::InputError("--hidden: no candidate");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shoal-tuner: design, train, predict, search and analyse the paper's ANN surrogate"};
  app.require_subcommand(1);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());

  // design
  at::DesignOptions design;
  std::string design_out = "design.csv";
  auto* design_cmd = app.add_subcommand("design", "a maximin Latin hypercube on Table 3's levels (design.csv)");
  design_cmd->add_option("--size", design.size, "vectors")->capture_default_str()->check(CLI::Range(2, 1 << 20));
  design_cmd->add_option("--seed", design.seed, "seed")->capture_default_str();
  design_cmd->add_option("-o,--output", design_out, "design.csv to write")->capture_default_str();

  // train
  std::string dataset, model_out = "model.json", hidden = "6,9,12,15,18";
  at::TrainingOptions training;
  bool exclude_collided = false;
  auto* train_cmd = app.add_subcommand("train", "train the surrogate on a dataset.csv (model.json)");
  train_cmd->add_option("--dataset", dataset, "dataset.csv")->required();
  train_cmd->add_option("-o,--output", model_out, "model.json to write")->capture_default_str();
  train_cmd->add_option("--seed", training.seed, "seed of the split, weights and order")->capture_default_str();
  train_cmd->add_option("--hidden", hidden, "hidden-unit candidates")->capture_default_str();
  train_cmd->add_option("--restarts", training.restarts, "restarts per candidate")->capture_default_str()->check(CLI::Range(1, 1000));
  train_cmd->add_option("--max-epochs", training.max_epochs, "epochs at most")->capture_default_str()->check(CLI::Range(1, 1000000));
  train_cmd->add_option("--patience", training.patience_epochs, "epochs without a better validation error before stopping")
      ->capture_default_str()->check(CLI::Range(1, 1000000));
  train_cmd->add_flag("--exclude-collided", exclude_collided, "leave collided runs out of training");

  // predict / search / sensitivity / optimise
  std::string model;
  std::optional<double> predict_l_opt;
  auto* predict_cmd = app.add_subcommand("predict", "l for parameter vectors read as JSON on stdin (one object a line, or an array)");
  predict_cmd->add_option("--model", model, "model.json")->required();
  predict_cmd->add_option("--l-opt", predict_l_opt, "also print delta = |l - l_opt| [m]");

  double l_opt = 2.6;
  unsigned threads = cores;
  std::size_t top = 1;
  auto* search_cmd = app.add_subcommand("search", "the exhaustive search over the 4^10 grid for the minimum delta");
  search_cmd->add_option("--model", model, "model.json")->required();
  search_cmd->add_option("--l-opt", l_opt, "l_opt [m] (eq. 22)")->capture_default_str();
  search_cmd->add_option("--threads", threads, "threads")->capture_default_str()->check(CLI::Range(1u, 1024u));
  search_cmd->add_option("--top", top, "how many of the best grid points to print")->capture_default_str()->check(CLI::Range(1, 1000));

  at::SobolOptions sobol;
  auto* sensitivity_cmd = app.add_subcommand("sensitivity", "Sobol first- and total-order indices of the surrogate");
  sensitivity_cmd->add_option("--model", model, "model.json")->required();
  sensitivity_cmd->add_option("--samples", sobol.base_samples, "base samples N")->capture_default_str()->check(CLI::Range(2, 10000000));
  sensitivity_cmd->add_option("--bootstrap", sobol.bootstrap, "bootstrap resamples")->capture_default_str()->check(CLI::Range(2, 100000));
  sensitivity_cmd->add_option("--seed", sobol.seed, "seed")->capture_default_str();

  at::OptimisationOptions optimise;
  optimise.max_evaluations = 2000;
  auto* optimise_cmd = app.add_subcommand("optimise", "NLopt BOBYQA on the surrogate over Table 3's continuous ranges");
  optimise_cmd->add_option("--model", model, "model.json")->required();
  optimise_cmd->add_option("--l-opt", optimise.l_opt_m, "l_opt [m]")->capture_default_str();
  optimise_cmd->add_option("--budget", optimise.max_evaluations, "evaluations")->capture_default_str()->check(CLI::Range(1, 10000000));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return at::kInputErrorExitCode;
  }

  try {
    if (*design_cmd) {
      const auto levels = at::maximin_latin_hypercube(design);
      std::vector<at::RunRequest> requests;
      for (const auto& l : levels) requests.push_back({requests.size(), at::values_of(l), 1});
      at::write_design(design_out, requests);
      const auto q = at::design_quality(levels);
      std::cout << design_out << ": " << requests.size() << " vectors, smallest squared distance " << q.min_distance_sq
                << " level steps^2 (" << q.pairs_at_min << " pairs)\n";
    } else if (*train_cmd) {
      training.hidden_candidates = parse_hidden(hidden);
      const auto samples = at::training_samples(at::read_dataset(dataset), !exclude_collided);
      const auto trained = at::train_surrogate(samples, training);
      std::ofstream(model_out) << at::model_to_json(trained, {{"samples", samples.size()}}).dump(1) << "\n";
      const auto& chosen = trained.runs[trained.chosen_run];
      std::cout << model_out << ": h = " << chosen.hidden_units << ", best epoch " << chosen.best_epoch << " of "
                << chosen.epochs_run << ", validation MSE " << chosen.best_validation_mse << " (normalised)\n";
    } else if (*predict_cmd) {
      const at::SurrogateModel m = at::read_model(model);
      for (const auto& v : read_vectors(std::cin)) {
        nlohmann::ordered_json out;
        out["l_m"] = m.surrogate.predict(v);
        if (predict_l_opt) out["delta_m"] = std::abs(out["l_m"].get<double>() - *predict_l_opt);
        if (!m.restarts.empty()) {
          std::vector<double> l;
          for (const auto& s : m.restarts) l.push_back(s.predict(v));
          out["restarts_l_m"] = l;
        }
        std::cout << out.dump() << "\n";
      }
    } else if (*search_cmd) {
      const at::SurrogateModel m = at::read_model(model);
      at::GridSearchOptions options;
      options.l_opt_m = l_opt;
      options.threads = threads;
      const auto start = std::chrono::steady_clock::now();
      auto best = at::exhaustive_search(m.surrogate, options);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (top > 1) {
        // The top K: group by every parameter (each point its own group).
        options.group_by = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
        options.max_results = top;
        best = at::exhaustive_search(m.surrogate, options);
      }
      for (const auto& p : best) {
        nlohmann::ordered_json out;
        out["grid_index"] = p.grid_index;
        out["parameters"] = at::parameter_vector_to_json(at::values_of(at::levels_of_grid_index(p.grid_index)));
        out["l_m"] = p.l_m;
        out["delta_m"] = p.delta_m;
        std::cout << out.dump() << "\n";
      }
      std::cerr << "shoal-tuner: " << at::kGridSize << " grid points in " << seconds << " s on " << threads << " thread(s)\n";
    } else if (*sensitivity_cmd) {
      const at::SurrogateModel m = at::read_model(model);
      const auto s = at::sobol_indices(m.surrogate, sobol);
      for (std::size_t p = 0; p < at::kParameterCount; ++p) {
        nlohmann::ordered_json out;
        out["parameter"] = at::parameters()[p].key;
        out["first"] = s.first[p];
        out["first_error"] = s.first_error[p];
        out["total"] = s.total[p];
        out["total_error"] = s.total_error[p];
        std::cout << out.dump() << "\n";
      }
    } else if (*optimise_cmd) {
      const at::SurrogateModel m = at::read_model(model);
      at::GridSearchOptions options;
      options.l_opt_m = optimise.l_opt_m;
      options.threads = cores;
      const auto start = at::values_of(at::levels_of_grid_index(at::exhaustive_search(m.surrogate, options).front().grid_index));
      const auto r = at::minimise_delta(
          [&](const at::ParameterVector& x, std::string&) { return std::optional<double>(m.surrogate.predict(x)); },
          start, optimise);
      nlohmann::ordered_json out;
      out["parameters"] = at::parameter_vector_to_json(r.best);
      out["delta_m"] = r.best_delta_m;
      out["evaluations"] = r.history.size();
      out["stop"] = r.stop_reason;
      std::cout << out.dump() << "\n";
    }
  } catch (const at::InputError& e) {
    std::cerr << "shoal-tuner: error: " << e.what() << std::endl;
    return at::kInputErrorExitCode;
  } catch (const std::exception& e) {
    std::cerr << "shoal-tuner: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
