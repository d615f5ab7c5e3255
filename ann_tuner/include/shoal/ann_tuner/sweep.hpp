#pragma once
// Parameter sweeps (issue 14): the cross product of grids × seeds, one `shoal run` per point and
// seed on the campaign runner (campaign.hpp), each finished run one row of results.csv at once
// (fsync), so an interrupted sweep resumes without running anything twice; summary.csv holds the
// mean and 95 % interval of every metric per grid point.
//
//   --grid KEY=V1,V2,…         values are YAML scalars, or (any value starting with '[') YAML
//   --grid 'KEY=[a,b];[c,d]'   flow lists separated by ';'
//
// results.csv: run, one column per grid key, seed, status, reason, then every metric of the run's
// metrics.json flattened to dotted names (objects by key, arrays of objects by index,
// `passages.0.l`; arrays of scalars as one "[a;b]" cell, true/false, null as empty), sorted. A run
// whose metrics bring a column the file lacks rewrites it (atomically) with the wider header.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shoal/ann_tuner/campaign.hpp"

namespace shoal::ann_tuner {

struct SweepGrid {
  std::string key;                  // a scenario's dotted key, e.g. comms.extra_latency_s
  std::vector<std::string> values;  // as given, each a YAML value
  bool operator==(const SweepGrid&) const = default;
};

// "KEY=V1,V2,…" (see above). @throws InputError naming the text for an empty key or value.
SweepGrid parse_grid(const std::string& text);

struct SweepRun {
  std::size_t index = 0;            // results.csv's `run`, from 0
  std::vector<std::string> values;  // one per grid, in grid order
  std::uint64_t seed = 1;
  bool operator==(const SweepRun&) const = default;
};

// Every grid point (the last grid fastest) × seeds first_seed … first_seed + seeds − 1, the seeds
// of one point together. @pre seeds >= 1
std::vector<SweepRun> sweep_runs(const std::vector<SweepGrid>& grids, int seeds, std::uint64_t first_seed);

// The run's `--set KEY=VALUE` strings.
std::vector<std::string> grid_sets(const std::vector<SweepGrid>& grids, const SweepRun& run);

// The number in a results cell: a decimal, or true/false as 1/0; nullopt for text or an empty cell.
std::optional<double> number_of(const std::string& text);

// metrics.json as dotted columns (see above).
std::map<std::string, std::string> flatten_metrics(const nlohmann::json& metrics);

// A CSV file as columns and rows by column name (a missing cell is empty).
struct Table {
  std::vector<std::string> columns;
  std::vector<std::map<std::string, std::string>> rows;
};
// Reads a table; with allow_torn_tail a last line without '\n' (a write cut by a kill) is cut
// off the file. A missing file is an empty table. @throws InputError on a malformed file.
Table read_table(const std::filesystem::path& file, bool allow_torn_tail = false);
// Writes it through a temp file, fsync and a rename.
void write_table(const std::filesystem::path& file, const Table& table);
// One CSV line with its '\n' (RFC 4180 quoting where needed).
std::string csv_line(const std::vector<std::string>& cells);

// Per grid point, in plan order: the grid values, `runs` and `ok` counts, then for every metric
// with a number (or true/false, counted as 1/0) in any run: <metric>.mean, <metric>.ci95 (the
// half width of the 95 % interval of the mean, Student's t; empty with one value) and <metric>.n.
Table summarise(const std::vector<SweepGrid>& grids, const std::vector<SweepRun>& plan, const Table& results);

struct SweepOptions {
  std::vector<SweepGrid> grids;
  int seeds = 1;
  std::uint64_t first_seed = 1;
  SimulationCommand simulation;  // binary, scenario, mode, the sets of every run, keep_records
  std::filesystem::path dir;     // sweeps/<id>: sweep.json, results.csv, summary.csv, runs/, runs.log
  // plots/<metric>.png of these metrics (ann_tuner/plot_sweep.py; empty: its defaults); none when false
  bool plots = true;
  std::vector<std::string> plot_metrics;
  // A run's `--set`s; unset: grid_sets (each grid key is a scenario key). A fault campaign
  // (experiment.hpp) has one grid, `case`, whose values name cases with sets of their own.
  std::function<std::vector<std::string>(const SweepRun&)> sets_of;
  // what the progress line calls it
  std::string label = "sweep";
  // More of the plan that sweep.json records, so a changed campaign in the same folder is refused.
  nlohmann::json plan_extra;
};

// Runs every run of the plan not in results.csv yet, then writes summary.csv and the plots; returns the
// results. @throws InputError when dir holds another sweep (sweep.json differs).
Table run_sweep(const SweepOptions& options, RunEngine& engine);

}  // namespace shoal::ann_tuner
