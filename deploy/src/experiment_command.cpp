// `shoal experiment CAMPAIGN.yaml` (issue 14): a fault campaign, every case over its seeds, one
// `shoal run` (this binary) each on the sweep's runner, into experiments/<id>/
// (ann_tuner/include/shoal/ann_tuner/experiment.hpp): results.csv row by row, then summary.csv,
// table.csv and table.md. The same command with the same --id resumes a killed campaign. Every
// case is loaded and validated before the first run, so a bad fault or key is exit 2.
#include <iostream>
#include <memory>
#include <thread>

#include "shoal/ann_tuner/experiment.hpp"
#include "shoal/ann_tuner/input_error.hpp"
#include "shoal/ann_tuner/slurm_engine.hpp"
#include "shoal/common/run_folder.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/instances.hpp"

namespace shoal::deploy {
namespace {

struct ExperimentCommandOptions {
  std::filesystem::path campaign;
  std::string id;  // empty: <UTC time>-<campaign name>
  std::filesystem::path experiments_dir = "experiments";
  std::string engine = "local";
  unsigned jobs = 1;
  bool keep_records = false;
};

int run_experiment(const ExperimentCommandOptions& o) {
  ann_tuner::ExperimentOptions experiment;
  try {
    experiment.plan = ann_tuner::load_experiment(o.campaign);
  } catch (const ann_tuner::InputError& e) {
    throw UsageError(e.what());
  }
  const ann_tuner::ExperimentPlan& plan = experiment.plan;
  // Every case, loaded and validated as its runs will load it (ConfigError -> exit 2).
  for (const ann_tuner::ExperimentCase& c : plan.cases) {
    std::vector<std::string> overrides = ann_tuner::case_sets(plan, c);
    overrides.push_back("run.mode=" + plan.mode);
    try {
      load_scenario(plan.scenario, overrides);
    } catch (const ConfigError& e) {
      throw UsageError(o.campaign.string() + ": case " + c.name + ": " + e.what());
    }
  }
  experiment.shoal_binary = default_bin_dir() / "shoal";
  require_folder("--experiments-dir", o.experiments_dir);
  experiment.dir = o.experiments_dir / (o.id.empty() ? utc_now_stamp() + "-" + plan.name : o.id);
  experiment.keep_records = o.keep_records;
  const std::size_t runs = plan.cases.size() * static_cast<std::size_t>(plan.seeds);
  std::cerr << "shoal: experiment " << plan.name << ": " << plan.cases.size() << " case(s) x " << plan.seeds
            << " seed(s) = " << runs << " runs (" << plan.mode << ", " << o.jobs << " at once) in "
            << experiment.dir.string() << "\nshoal: resume a stopped campaign with the same command and --id "
            << experiment.dir.filename().string() << std::endl;
  const auto engine = ann_tuner::make_run_engine(o.engine, o.jobs, experiment.dir / "slurm", "shoal-experiment");
  ann_tuner::Table table;
  try {
    table = ann_tuner::run_experiment(experiment, *engine);
  } catch (const ann_tuner::InputError& e) {
    throw UsageError(e.what());
  }
  std::cout << ann_tuner::experiment_markdown(plan, table) << "\ntable: " << (experiment.dir / "table.md").string()
            << "\nresults: " << (experiment.dir / "results.csv").string() << std::endl;
  int failed = 0;
  for (const auto& row : table.rows) {
    const std::string& effect = row.at("faults_took_effect");
    if (effect.rfind("NO", 0) == 0) {
      std::cerr << "shoal: case " << row.at("case") << ": a fault took no effect in " << effect.substr(4)
                << " (results.csv: fault_checks.faults.N.evidence): a failed experiment" << std::endl;
      ++failed;
    }
  }
  return failed ? 1 : 0;
}

}  // namespace

Subcommand add_experiment_command(CLI::App& app) {
  auto o = std::make_shared<ExperimentCommandOptions>();
  o->jobs = std::max(1u, std::thread::hardware_concurrency());
  CLI::App* c = app.add_subcommand("experiment", "a fault campaign: every case x seed, one run each, into experiments/<id>/");
  c->add_option("campaign", o->campaign, "campaign YAML file (docs/experiments.md, \"Fault campaigns\")")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--id", o->id, "the campaign's folder name under --experiments-dir (an existing one is resumed)");
  c->add_option("--experiments-dir", o->experiments_dir, "where campaign folders are created")->capture_default_str();
  c->add_option("--engine", o->engine, "local (child processes here) | slurm (one sbatch job array; --jobs is its limit)")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "slurm"}));
  c->add_option("--jobs", o->jobs, "runs at once (default: the cores)")->check(CLI::Range(1u, 1024u));
  c->add_flag("--keep-records", o->keep_records, "keep every run's CSV records and plots");
  return {c, [o] { return run_experiment(*o); }};
}

}  // namespace shoal::deploy
