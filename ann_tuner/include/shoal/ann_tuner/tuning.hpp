#pragma once
// The whole pipeline of issue 12 (`shoal tune SCENARIO`), on the library's pieces:
//   design (design.csv) -> campaign (dataset.csv) -> training (model.json) -> test runs
//   (test.csv) -> exhaustive search -> Sobol indices -> NLopt on the surrogate -> NLopt on the
//   simulator (direct.csv) -> verification of P_opt, the next candidates and both NLopt optima
//   over several seeds (verification.csv) -> summary.json, predictions.csv, report.md, plots.
// Every campaign step is resumable: run the same command with the same folder and it skips
// what is in its CSV. The folder's tuning.json pins what defines the tuning; a different
// command on the same folder is refused.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shoal/ann_tuner/campaign.hpp"
#include "shoal/ann_tuner/sensitivity.hpp"
#include "shoal/ann_tuner/training.hpp"

namespace shoal::ann_tuner {

struct TuningOptions {
  std::filesystem::path output_dir;   // tuning/<id>
  SimulationCommand simulation;       // scenario, mode, extra --set (e.g. run.duration_s)
  std::string scenario_name;          // for the report
  double l_opt_m = 2.6;               // [m] eq. 22, from the scenario
  std::uint64_t seed = 1;             // runs' scenario seed, the design's and the training's seed
  std::size_t design_size = 80;       // >= 4
  std::size_t test_runs = 20;
  std::size_t verification_candidates = 10;  // P_opt and the next ones
  std::size_t verification_seeds = 3;        // >= 1
  std::size_t direct_budget = 100;           // simulations for NLopt on the simulator; 0 skips it
  std::size_t surrogate_budget = 2000;       // surrogate evaluations for NLopt on the surrogate
  double influential_threshold = 0.05;       // total-order Sobol index that makes a parameter influential
  bool train_on_collided = true;             // collided runs have a measured l; see report.md
  unsigned jobs = 1;                         // simulations at once
  unsigned search_threads = 1;
  TrainingOptions training;
  SobolOptions sobol;
  bool plots = true;                         // run plot_tuning.py (python3 + matplotlib)
};

// The training samples of a dataset: rows whose status measured l (collided ones only when asked).
std::vector<TrainingSample> training_samples(const std::vector<RunResult>& rows, bool include_collided);

// Runs (or resumes) the pipeline; returns summary.json's document. Throws InputError for a
// folder that holds another tuning or a malformed file in it.
nlohmann::json run_tuning(const TuningOptions& options, RunEngine& engine);

// Where plot_tuning.py lives: $SHOAL_SOURCE_DIR/ann_tuner, else this source tree's ann_tuner/.
std::filesystem::path plot_script();

}  // namespace shoal::ann_tuner
