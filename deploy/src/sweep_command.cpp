// `shoal sweep SCENARIO --grid KEY=V1,V2,… [--grid …] --seeds N` (issue 14): the cross product of
// grids × seeds, one `shoal run` (this binary) each on the campaign runner, into
// sweeps/<id>/ (ann_tuner/include/shoal/ann_tuner/sweep.hpp): results.csv row by row as runs
// finish, summary.csv and plots at the end. The same command with the same --id resumes a
// killed sweep without running anything twice. Every grid point is loaded and validated before
// the first run starts, so a key that does not exist or a value out of range is exit 2.
#include <iostream>
#include <limits>
#include <memory>
#include <thread>

#include "shoal/ann_tuner/input_error.hpp"
#include "shoal/ann_tuner/slurm_engine.hpp"
#include "shoal/ann_tuner/sweep.hpp"
#include "shoal/common/run_folder.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/common/yaml_reader.hpp"
#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/instances.hpp"

namespace shoal::deploy {
namespace {

struct SweepCommandOptions {
  std::filesystem::path scenario;
  std::vector<std::string> grids;
  int seeds = 1;
  std::uint64_t first_seed = 1;
  std::string id;  // empty: <UTC time>-<scenario>
  std::filesystem::path sweeps_dir = "sweeps";
  std::string mode = "inprocess";
  std::string engine = "local";
  std::vector<std::string> sets;
  std::optional<double> duration_s;
  unsigned jobs = 1;
  bool keep_records = false;
  bool no_plots = false;
  std::vector<std::string> plot_metrics;
};

std::string default_id(const std::string& name) {
  return utc_now_stamp() + "-" + name;
}

int run_sweep(SweepCommandOptions& o) {
  std::vector<std::string> sets = o.sets;
  if (o.duration_s) sets.push_back("run.duration_s=" + format_number(*o.duration_s));
  ann_tuner::SweepOptions sweep;
  try {
    for (const std::string& g : o.grids) sweep.grids.push_back(ann_tuner::parse_grid(g));
  } catch (const ann_tuner::InputError& e) {
    throw UsageError(e.what());
  }
  for (std::size_t i = 0; i < sweep.grids.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (sweep.grids[i].key == sweep.grids[j].key) throw UsageError("--grid " + sweep.grids[i].key + " given twice");
    }
  }
  // The seeds are first, first + 1, ...: the last must not wrap past 2^64 - 1.
  const auto more_seeds = static_cast<std::uint64_t>(o.seeds - 1);
  if (o.first_seed > std::numeric_limits<std::uint64_t>::max() - more_seeds) {
    throw UsageError("--seed " + std::to_string(o.first_seed) + " with --seeds " + std::to_string(o.seeds) +
                     ": the last seed would pass " + std::to_string(std::numeric_limits<std::uint64_t>::max()));
  }
  sweep.seeds = o.seeds;
  sweep.first_seed = o.first_seed;

  // Every grid point, loaded and validated as its runs will load it (ConfigError -> exit 2).
  const std::vector<ann_tuner::SweepRun> plan = ann_tuner::sweep_runs(sweep.grids, o.seeds, o.first_seed);
  std::string name;
  for (std::size_t r = 0; r < plan.size(); r += static_cast<std::size_t>(o.seeds)) {
    std::vector<std::string> overrides = sets;
    overrides.push_back("run.mode=" + o.mode);
    const std::vector<std::string> grid = ann_tuner::grid_sets(sweep.grids, plan[r]);
    overrides.insert(overrides.end(), grid.begin(), grid.end());
    name = load_scenario(o.scenario, overrides).name;
  }

  require_folder("--sweeps-dir", o.sweeps_dir);
  sweep.dir = o.sweeps_dir / (o.id.empty() ? default_id(name) : o.id);
  sweep.simulation.shoal_binary = default_bin_dir() / "shoal";
  sweep.simulation.scenario = std::filesystem::absolute(o.scenario);
  sweep.simulation.mode = o.mode;
  sweep.simulation.sets = sets;
  sweep.simulation.keep_records = o.keep_records;
  sweep.plots = !o.no_plots;
  sweep.plot_metrics = o.plot_metrics;
  std::cerr << "shoal: sweep " << name << ": " << plan.size() / static_cast<std::size_t>(o.seeds)
            << " grid point(s) x " << o.seeds << " seed(s) = " << plan.size() << " runs (" << o.mode << ", "
            << o.jobs << " at once) in " << sweep.dir.string()
            << "\nshoal: resume a stopped sweep with the same command and --id " << sweep.dir.filename().string()
            << std::endl;
  const auto engine = ann_tuner::make_run_engine(o.engine, o.jobs, sweep.dir / "slurm", "shoal-sweep");
  try {
    ann_tuner::run_sweep(sweep, *engine);
  } catch (const ann_tuner::InputError& e) {
    throw UsageError(e.what());
  }
  std::cout << "results: " << (sweep.dir / "results.csv").string() << "\nsummary: "
            << (sweep.dir / "summary.csv").string() << std::endl;
  return 0;
}

}  // namespace

Subcommand add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepCommandOptions>();
  o->jobs = std::max(1u, std::thread::hardware_concurrency());
  CLI::App* c = app.add_subcommand("sweep", "a grid of scenario values x seeds, one run each, into sweeps/<id>/");
  c->add_option("scenario", o->scenario, "scenario YAML file")->required()->check(CLI::ExistingFile);
  c->add_option("--grid", o->grids,
                "KEY=V1,V2,... one grid (repeat for a cross product; none: the seeds alone); list values: "
                "'KEY=[a,b];[c,d]'");
  c->add_option("--seeds", o->seeds, "seeds per grid point")->capture_default_str()->check(CLI::Range(1, 100000));
  c->add_option("--seed", o->first_seed, "the first seed (then +1, +2, ...)")->capture_default_str()->check(seed_check());
  c->add_option("--id", o->id, "the sweep's folder name under --sweeps-dir (an existing one is resumed)");
  c->add_option("--sweeps-dir", o->sweeps_dir, "where sweep folders are created")->capture_default_str();
  c->add_option("--mode", o->mode, "inprocess | lockstep (each lockstep run in its own DDS domain)")
      ->capture_default_str()
      ->check(CLI::IsMember({"inprocess", "lockstep"}));
  c->add_option("--engine", o->engine, "local (child processes here) | slurm (one sbatch job array; --jobs is its limit)")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "slurm"}));
  c->add_option("--set", o->sets, "override a scenario value for every run (repeat)");
  c->add_option("--duration", o->duration_s, "[s] simulated time of every run (run.duration_s)")
      ->check(CLI::PositiveNumber);
  c->add_option("--jobs", o->jobs, "runs at once (default: the cores)")->check(CLI::Range(1u, 1024u));
  c->add_flag("--keep-records", o->keep_records, "keep every run's CSV records and plots");
  c->add_option("--plot", o->plot_metrics,
                "a metric to plot against the first grid key (repeat; default: delta, object clearance, "
                "lateral tracking and localisation error)");
  c->add_flag("--no-plots", o->no_plots, "no plots in the sweep folder");
  return {c, [o] { return run_sweep(*o); }};
}

}  // namespace shoal::deploy
