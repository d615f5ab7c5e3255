#pragma once
// Fault campaigns (issue 14): `shoal experiment CAMPAIGN.yaml` runs every case of a campaign
// over its seeds on the sweep's runner (sweep.hpp: one grid, `case`, resumable results.csv,
// summary.csv per case), then checks that every scheduled fault took effect in every run and
// writes the campaign's table.
//
// CAMPAIGN.yaml (docs/experiments.md, "Fault campaigns"):
//   name: downlink                  # optional; names the campaign folder (default: the file's stem)
//   scenario: ../scenarios/paper.yaml   # relative to the campaign file
//   mode: inprocess                 # inprocess | lockstep | realtime (process faults need processes)
//   seeds: 3                        # per case; first_seed: 1
//   set: [run.duration_s=200, failsafe.enabled=true]   # for every run
//   cases:                          # >= 1; names unique, letters, digits, '_', '-', '.'
//     - name: baseline              # no faults: the reference of the table
//     - name: downlink-60s
//       faults: [{kind: cut_downlink, at_s: 60, duration_s: 60}]   # the scenario's fault syntax
//       set: [failsafe.hold_after_missed_cycles=4]                  # more sets for this case
// A case's faults replace the scenario's. Every case is loaded and validated as its runs will
// load it before the first run starts. Fault kinds and modes: the channel's and the sensors' run
// in every mode; kill needs processes (lockstep, realtime), stop realtime (the scenario loader
// refuses the rest, naming the fault).
//
// Results, in experiments/<id>/: results.csv (run, case, seed, status, reason, every metric
// flattened, as a sweep's; `fault_checks.*` say per fault whether it took effect and why),
// summary.csv, and table.md / table.csv: per case the runs, how many succeeded, whether every
// fault took effect in every run (a fault that did nothing fails the experiment), the first
// failsafe stage after the first fault (mean over runs that had one), the object's largest
// lateral error after the first fault, δ and the minimum clearance (a baseline case without faults
// gives the reference rows).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "shoal/ann_tuner/sweep.hpp"

namespace shoal::ann_tuner {

struct ExperimentCase {
  std::string name;
  std::string faults_yaml = "[]";  // the case's faults as one flow YAML list, for --set faults=…
  std::vector<std::string> sets;
  bool operator==(const ExperimentCase&) const = default;
};

struct ExperimentPlan {
  std::string name;
  std::filesystem::path scenario;  // absolute
  std::string mode = "inprocess";
  int seeds = 1;
  std::uint64_t first_seed = 1;
  std::vector<std::string> sets;
  std::vector<ExperimentCase> cases;
};

// Reads CAMPAIGN.yaml. @throws InputError naming the file and the key for anything malformed.
ExperimentPlan load_experiment(const std::filesystem::path& file);

// The `--set`s of one case's runs: the campaign's, then faults=…, then the case's.
std::vector<std::string> case_sets(const ExperimentPlan& plan, const ExperimentCase& c);

// One row per case of the campaign table, from results.csv (see above).
Table experiment_table(const ExperimentPlan& plan, const Table& results);
// The same as Markdown.
std::string experiment_markdown(const ExperimentPlan& plan, const Table& table);

struct ExperimentOptions {
  ExperimentPlan plan;
  std::filesystem::path shoal_binary;
  std::filesystem::path dir;  // experiments/<id>
  bool keep_records = false;
};

// Runs what results.csv lacks, then writes summary.csv, table.csv and table.md; returns the
// table. @throws InputError when dir holds another campaign.
Table run_experiment(const ExperimentOptions& options, RunEngine& engine);

}  // namespace shoal::ann_tuner
