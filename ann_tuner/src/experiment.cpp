#include "shoal/ann_tuner/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "shoal/ann_tuner/dataset.hpp"
#include "shoal/ann_tuner/input_error.hpp"

namespace shoal::ann_tuner {
namespace {

const std::set<std::string> kCampaignKeys{"name", "scenario", "mode", "seeds", "first_seed", "set", "cases"};
const std::set<std::string> kCaseKeys{"name", "faults", "set"};

bool good_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
}

std::vector<std::string> string_list(const YAML::Node& node, const std::string& where) {
  std::vector<std::string> out;
  if (!node) return out;
  if (!node.IsSequence()) throw InputError(where + ": expected a list of KEY=VALUE strings");
  for (const YAML::Node& item : node) {
    if (!item.IsScalar() || item.as<std::string>().find('=') == std::string::npos) {
      throw InputError(where + ": every item is a KEY=VALUE string");
    }
    out.push_back(item.as<std::string>());
  }
  return out;
}

void refuse_unknown(const YAML::Node& map, const std::set<std::string>& known, const std::string& where) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string allowed;
      for (const std::string& k : known) allowed += (allowed.empty() ? "" : ", ") + k;
      throw InputError(where + ": key '" + key + "' is not known; allowed: " + allowed);
    }
  }
}

std::string flow(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node;
  return out.c_str();
}

std::optional<double> number(const std::map<std::string, std::string>& row, const std::string& key) {
  const auto it = row.find(key);
  return it == row.end() ? std::nullopt : number_of(it->second);
}

bool is_true(const std::map<std::string, std::string>& row, const std::string& key) {
  const auto it = row.find(key);
  return it != row.end() && it->second == "true";
}

std::string fixed(double x, int digits) {
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << x;
  return text.str();
}

// Mean of the values, "" with none.
std::string mean_text(const std::vector<double>& xs, int digits) {
  if (xs.empty()) return "";
  double sum = 0.0;
  for (double x : xs) sum += x;
  return fixed(sum / static_cast<double>(xs.size()), digits);
}

std::size_t fault_count(const ExperimentCase& c) { return YAML::Load(c.faults_yaml).size(); }

}  // namespace

ExperimentPlan load_experiment(const std::filesystem::path& file) {
  const std::string name = file.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InputError(name + ": " + e.what());
  }
  if (!root.IsMap()) throw InputError(name + ": expected a mapping (scenario, cases, ...)");
  refuse_unknown(root, kCampaignKeys, name);
  ExperimentPlan plan;
  try {
    plan.name = root["name"] ? root["name"].as<std::string>() : file.stem().string();
    if (!good_name(plan.name)) throw InputError(name + ": name '" + plan.name + "': letters, digits, '_', '-', '.'");
    if (!root["scenario"]) throw InputError(name + ": key 'scenario' is missing (the scenario YAML, relative to this file)");
    plan.scenario = std::filesystem::absolute(file).parent_path() / root["scenario"].as<std::string>();
    if (!std::filesystem::is_regular_file(plan.scenario)) {
      throw InputError(name + ": scenario " + plan.scenario.string() + " is not a file");
    }
    plan.scenario = std::filesystem::weakly_canonical(plan.scenario);
    if (root["mode"]) plan.mode = root["mode"].as<std::string>();
    if (plan.mode != "inprocess" && plan.mode != "lockstep" && plan.mode != "realtime") {
      throw InputError(name + ": mode '" + plan.mode + "': inprocess, lockstep or realtime (docs/experiments.md says "
                       "which fault kinds each supports)");
    }
    if (root["seeds"]) plan.seeds = root["seeds"].as<int>();
    if (plan.seeds < 1) throw InputError(name + ": seeds must be >= 1");
    if (root["first_seed"]) plan.first_seed = root["first_seed"].as<std::uint64_t>();
    plan.sets = string_list(root["set"], name + ": set");
    const YAML::Node cases = root["cases"];
    if (!cases || !cases.IsSequence() || cases.size() == 0) throw InputError(name + ": cases: a list of at least one case");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const YAML::Node c = cases[i];
      const std::string where = name + ": cases." + std::to_string(i);
      if (!c.IsMap()) throw InputError(where + ": a case is a mapping (name, faults, set)");
      refuse_unknown(c, kCaseKeys, where);
      ExperimentCase out;
      if (!c["name"]) throw InputError(where + ": key 'name' is missing");
      out.name = c["name"].as<std::string>();
      if (!good_name(out.name)) throw InputError(where + ".name '" + out.name + "': letters, digits, '_', '-', '.'");
      if (!seen.insert(out.name).second) throw InputError(where + ".name '" + out.name + "': given twice");
      if (c["faults"]) {
        if (!c["faults"].IsSequence()) throw InputError(where + ".faults: a list of faults (the scenario's syntax)");
        out.faults_yaml = flow(c["faults"]);
      }
      out.sets = string_list(c["set"], where + ".set");
      plan.cases.push_back(std::move(out));
    }
  } catch (const YAML::Exception& e) {
    throw InputError(name + ": " + e.what());
  }
  return plan;
}

std::vector<std::string> case_sets(const ExperimentPlan& plan, const ExperimentCase& c) {
  std::vector<std::string> sets = plan.sets;
  sets.push_back("faults=" + c.faults_yaml);
  sets.insert(sets.end(), c.sets.begin(), c.sets.end());
  return sets;
}

Table experiment_table(const ExperimentPlan& plan, const Table& results) {
  Table table;
  table.columns = {"case",          "faults",        "runs",          "succeeded",         "faults_took_effect",
                   "failsafe_runs", "aborted_runs",  "detected_after_s", "max_lateral_after_m", "delta_m",
                   "min_clearance_m"};
  for (const ExperimentCase& c : plan.cases) {
    std::size_t runs = 0, succeeded = 0, effective = 0, failsafe = 0, aborted = 0;
    std::vector<double> detected, lateral, delta, clearance;
    for (const auto& row : results.rows) {
      const auto it = row.find("case");
      if (it == row.end() || it->second != c.name) continue;
      ++runs;
      succeeded += is_true(row, "success") ? 1 : 0;
      effective += is_true(row, "fault_checks.all_took_effect") ? 1 : 0;
      failsafe += is_true(row, "failsafe.tripped") ? 1 : 0;
      aborted += is_true(row, "failsafe.aborted") ? 1 : 0;
      if (const auto x = number(row, "fault_checks.faults.0.detected_after_s")) detected.push_back(*x);
      if (const auto x = number(row, "fault_checks.faults.0.max_lateral_after_m")) lateral.push_back(*x);
      if (const auto x = number(row, "delta")) delta.push_back(*x);
      if (const auto x = number(row, "clearance.object_obstacle_m")) clearance.push_back(*x);
    }
    const std::size_t faults = fault_count(c);
    std::map<std::string, std::string>& out = table.rows.emplace_back();
    out["case"] = c.name;
    out["faults"] = std::to_string(faults);
    out["runs"] = std::to_string(runs);
    out["succeeded"] = std::to_string(succeeded);
    out["faults_took_effect"] = faults == 0 ? "n/a" : effective == runs ? "yes" : "NO: " + std::to_string(runs - effective) + " of " + std::to_string(runs) + " runs";
    out["failsafe_runs"] = std::to_string(failsafe);
    out["aborted_runs"] = std::to_string(aborted);
    out["detected_after_s"] = detected.empty() ? "" : mean_text(detected, 2) + " (" + std::to_string(detected.size()) + " runs)";
    out["max_lateral_after_m"] = mean_text(lateral, 3);
    out["delta_m"] = mean_text(delta, 3);
    out["min_clearance_m"] = mean_text(clearance, 3);
  }
  return table;
}

std::string experiment_markdown(const ExperimentPlan& plan, const Table& table) {
  std::ostringstream md;
  md << "# Fault campaign " << plan.name << "\n\n"
     << "Scenario `" << plan.scenario.string() << "`, mode " << plan.mode << ", " << plan.seeds << " seed(s) from "
     << plan.first_seed << " per case.\n\n"
     << "| case | faults | runs | succeeded | faults took effect | runs with a failsafe stage | runs that aborted "
        "| first failsafe after the first fault [s] | max lateral error after the first fault [m] | δ [m] "
        "| min clearance [m] |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : table.rows) {
    md << "|";
    for (const std::string& column : table.columns) {
      const auto it = row.find(column);
      md << " " << (it == row.end() ? "" : it->second) << " |";
    }
    md << "\n";
  }
  md << "\nMeans over the runs of each case; δ and clearance are empty where the object never passed the "
        "obstacle. A fault that took no effect (results.csv: fault_checks.faults.N.evidence) fails the "
        "experiment.\n";
  return md.str();
}

Table run_experiment(const ExperimentOptions& o, RunEngine& engine) {
  SweepOptions sweep;
  SweepGrid grid{.key = "case", .values = {}};
  nlohmann::json cases = nlohmann::json::array();
  for (const ExperimentCase& c : o.plan.cases) {
    grid.values.push_back(c.name);
    cases.push_back({{"name", c.name}, {"sets", case_sets(o.plan, c)}});
  }
  sweep.grids = {grid};
  sweep.seeds = o.plan.seeds;
  sweep.first_seed = o.plan.first_seed;
  sweep.simulation.shoal_binary = o.shoal_binary;
  sweep.simulation.scenario = o.plan.scenario;
  sweep.simulation.mode = o.plan.mode;
  sweep.simulation.keep_records = o.keep_records;
  sweep.dir = o.dir;
  sweep.plots = false;
  sweep.label = "experiment";
  sweep.plan_extra = {{"campaign", o.plan.name}, {"cases", cases}};
  sweep.sets_of = [&o](const SweepRun& run) {
    const auto c = std::find_if(o.plan.cases.begin(), o.plan.cases.end(),
                                [&](const ExperimentCase& x) { return x.name == run.values.at(0); });
    return case_sets(o.plan, *c);
  };
  const Table results = run_sweep(sweep, engine);
  const Table table = experiment_table(o.plan, results);
  write_table(o.dir / "table.csv", table);
  write_atomically(o.dir / "table.md", experiment_markdown(o.plan, table));
  return table;
}

}  // namespace shoal::ann_tuner
