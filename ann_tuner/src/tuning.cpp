#include "shoal/ann_tuner/tuning.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "shoal/ann_tuner/design.hpp"
#include "shoal/ann_tuner/grid_search.hpp"
#include "shoal/ann_tuner/input_error.hpp"
#include "shoal/ann_tuner/model_file.hpp"
#include "shoal/ann_tuner/optimisation.hpp"

namespace shoal::ann_tuner {
namespace {

void say(const std::string& text) { std::cerr << "shoal-tuner: " << text << std::endl; }

void write_text(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
  }
  std::filesystem::rename(tmp, file);
}

// What defines a tuning: a second command on the same folder must agree on all of it.
nlohmann::json identity(const TuningOptions& o) {
  return {{"scenario", std::filesystem::absolute(o.simulation.scenario).string()},
          {"mode", o.simulation.mode},
          {"sets", o.simulation.sets},
          {"seed", o.seed},
          {"design_size", o.design_size},
          {"test_runs", o.test_runs},
          {"verification_candidates", o.verification_candidates},
          {"verification_seeds", o.verification_seeds},
          {"direct_budget", o.direct_budget},
          {"l_opt_m", o.l_opt_m}};
}

void pin_identity(const TuningOptions& o) {
  const std::filesystem::path file = o.output_dir / "tuning.json";
  const nlohmann::json wanted = identity(o);
  if (std::filesystem::exists(file)) {
    std::ifstream in(file);
    const nlohmann::json held = nlohmann::json::parse(in, nullptr, false);
    if (held.is_discarded()) throw InputError(file.string() + ":1: not valid JSON");
    for (const auto& [key, value] : wanted.items()) {
      if (!held.contains(key) || held[key] != value) {
        throw InputError(file.string() + ": field " + key + " is " + (held.contains(key) ? held[key].dump() : "missing") +
                         " but this command says " + value.dump() + ": the folder holds another tuning");
      }
    }
    return;
  }
  write_text(file, wanted.dump(2) + "\n");
}

std::vector<RunRequest> requests_of(const std::vector<LevelVector>& points, std::uint64_t seed) {
  std::vector<RunRequest> requests;
  for (const LevelVector& levels : points) requests.push_back({requests.size(), values_of(levels), seed});
  return requests;
}

Campaign campaign(const TuningOptions& o, const std::string& name) {
  return Campaign({o.output_dir / (name + ".csv"), o.output_dir / "runs" / name, o.output_dir / "runs" / (name + ".log")});
}

nlohmann::ordered_json vector_json(const ParameterVector& v) { return parameter_vector_to_json(v); }

struct ErrorStats {
  std::size_t count = 0;
  double mae = 0.0, variance = 0.0, r = 0.0;
};

// Mean absolute error of predicted against simulated l, the variance of the absolute errors,
// and Pearson's R.
ErrorStats error_stats(const std::vector<double>& predicted, const std::vector<double>& simulated) {
  ErrorStats s;
  s.count = predicted.size();
  if (s.count == 0) return s;
  std::vector<double> abs_error;
  double mp = 0, ms = 0;
  for (std::size_t i = 0; i < s.count; ++i) {
    abs_error.push_back(std::abs(predicted[i] - simulated[i]));
    s.mae += abs_error.back();
    mp += predicted[i];
    ms += simulated[i];
  }
  const double n = static_cast<double>(s.count);
  s.mae /= n;
  mp /= n;
  ms /= n;
  double spp = 0, sss = 0, sps = 0;
  for (std::size_t i = 0; i < s.count; ++i) {
    s.variance += (abs_error[i] - s.mae) * (abs_error[i] - s.mae);
    spp += (predicted[i] - mp) * (predicted[i] - mp);
    sss += (simulated[i] - ms) * (simulated[i] - ms);
    sps += (predicted[i] - mp) * (simulated[i] - ms);
  }
  s.variance = s.count > 1 ? s.variance / (n - 1.0) : 0.0;
  s.r = spp > 0 && sss > 0 ? sps / std::sqrt(spp * sss) : 0.0;
  return s;
}

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"count", s.count}, {"mae_m", s.mae}, {"abs_error_variance_m2", s.variance}, {"r", s.r}};
}

std::string fixed(double x, int digits = 3) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << x;
  return out.str();
}

std::string vector_text(const ParameterVector& v) {
  std::string text = "(";
  for (std::size_t p = 0; p < kParameterCount; ++p) text += (p ? ", " : "") + exact_decimal(std::round(v[p] * 1e4) / 1e4);
  return text + ")";
}

}  // namespace

std::vector<TrainingSample> training_samples(const std::vector<RunResult>& rows, bool include_collided) {
  std::vector<TrainingSample> samples;
  for (const RunResult& row : rows) {
    if (row.status == RunStatus::kOk || (include_collided && row.status == RunStatus::kCollided)) {
      samples.push_back({row.request.values, *row.l_m, row.request.index});
    }
  }
  return samples;
}

nlohmann::json run_tuning(const TuningOptions& o, RunEngine& engine) {
  if (o.design_size < 4) throw std::invalid_argument("the design needs at least 4 vectors");
  if (o.verification_seeds < 1) throw std::invalid_argument("verification needs at least one seed");
  std::filesystem::create_directories(o.output_dir);
  pin_identity(o);

  // 1. Design of experiments, written before any run.
  DesignOptions design_options;
  design_options.size = o.design_size;
  design_options.seed = o.seed;
  const std::vector<LevelVector> design_levels = maximin_latin_hypercube(design_options);
  const std::vector<RunRequest> design = requests_of(design_levels, o.seed);
  const std::filesystem::path design_file = o.output_dir / "design.csv";
  if (std::filesystem::exists(design_file)) {
    if (read_design(design_file) != design) {
      throw InputError(design_file.string() + ": differs from the design this command makes: the folder holds another tuning");
    }
  } else {
    write_design(design_file, design);
  }
  const DesignQuality quality = design_quality(design_levels);
  say("design: " + std::to_string(design.size()) + " vectors (maximin Latin hypercube, smallest distance " +
      fixed(std::sqrt(double(quality.min_distance_sq)), 2) + " level steps) in " + design_file.string());

  // 2. The campaign.
  const auto t_campaign = std::chrono::steady_clock::now();
  // [s] wall time of each stage, in the order they run (summary.json's stage_wall_s)
  nlohmann::ordered_json stage_wall_s;
  auto t_stage = t_campaign;
  const auto stage_done = [&](const char* name) {
    const auto now = std::chrono::steady_clock::now();
    stage_wall_s[name] = std::chrono::duration<double>(now - t_stage).count();
    t_stage = now;
  };
  const std::vector<RunResult> rows = campaign(o, "dataset").run(design, engine, o.simulation, "design campaign");
  std::map<std::string, int> status_counts;
  double l_min = INFINITY, l_max = -INFINITY;
  for (const RunResult& r : rows) {
    ++status_counts[to_string(r.status)];
    if (r.l_m) {
      l_min = std::min(l_min, *r.l_m);
      l_max = std::max(l_max, *r.l_m);
    }
  }

  stage_done("design_runs");

  // 3. Training.
  const std::vector<TrainingSample> samples = training_samples(rows, o.train_on_collided);
  if (samples.size() < 4) {
    throw std::runtime_error("only " + std::to_string(samples.size()) + " of " + std::to_string(rows.size()) +
                             " design runs measured l (see " + (o.output_dir / "dataset.csv").string() +
                             "): too few to train; is the run long enough for the object to pass the obstacle?");
  }
  TrainingOptions training = o.training;
  training.seed = o.seed;
  const auto t_train = std::chrono::steady_clock::now();
  const TrainedSurrogate trained = train_surrogate(samples, training);
  const double train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_train).count();
  const TrainingRun& chosen = trained.runs[trained.chosen_run];
  write_text(o.output_dir / "model.json",
             model_to_json(trained, {{"samples", samples.size()}, {"train_on_collided", o.train_on_collided},
                                     {"training_s", train_s}})
                     .dump(1) +
                 "\n");
  say("trained: h = " + std::to_string(chosen.hidden_units) + ", restart " + std::to_string(chosen.restart) +
      ", best epoch " + std::to_string(chosen.best_epoch) + " of " + std::to_string(chosen.epochs_run) + ", " +
      fixed(train_s, 1) + " s");
  const Surrogate& surrogate = trained.surrogate;
  stage_done("training");

  // 4. Test simulations at new grid points.
  std::set<std::uint64_t> used;
  for (const LevelVector& levels : design_levels) used.insert(grid_index_of(levels));
  const std::vector<RunRequest> test_requests = requests_of(random_grid_points(o.test_runs, o.seed + 1000003, used), o.seed);
  const std::vector<RunResult> test_rows =
      o.test_runs ? campaign(o, "test").run(test_requests, engine, o.simulation, "test runs") : std::vector<RunResult>{};
  stage_done("test_runs");

  // Predictions against simulations, per subset (the paper's Figure 5).
  std::ostringstream predictions;
  predictions << "subset,design_index,status,l_simulated_m,l_predicted_m\n";
  std::map<std::size_t, std::string> subset_of;
  const char* subset_names[3] = {"train", "validation", "test_split"};
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i : trained.split_design_indices[k]) subset_of[i] = subset_names[k];
  }
  std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> by_subset;
  for (const TrainingSample& s : samples) {
    const double p = surrogate.predict(s.values);
    predictions << subset_of[s.design_index] << "," << s.design_index << ",,"
                << exact_decimal(s.l_m) << "," << exact_decimal(p) << "\n";
    by_subset[subset_of[s.design_index]].first.push_back(p);
    by_subset[subset_of[s.design_index]].second.push_back(s.l_m);
  }
  for (const RunResult& r : test_rows) {
    if (!r.l_m) continue;
    const double p = surrogate.predict(r.request.values);
    predictions << "test_runs," << r.request.index << "," << to_string(r.status) << "," << exact_decimal(*r.l_m)
                << "," << exact_decimal(p) << "\n";
    by_subset["test_runs"].first.push_back(p);
    by_subset["test_runs"].second.push_back(*r.l_m);
  }
  write_text(o.output_dir / "predictions.csv", predictions.str());
  const ErrorStats test = error_stats(by_subset["test_runs"].first, by_subset["test_runs"].second);

  // 5. Exhaustive search.
  GridSearchOptions search;
  search.l_opt_m = o.l_opt_m;
  search.threads = std::max(1u, o.search_threads);
  const auto t_search = std::chrono::steady_clock::now();
  const GridPoint optimum = exhaustive_search(surrogate, search).front();
  const double grid_search_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_search).count();
  const ParameterVector p_opt = values_of(levels_of_grid_index(optimum.grid_index));
  say("exhaustive search: " + std::to_string(kGridSize) + " points in " + fixed(grid_search_s, 3) + " s; P_opt " +
      vector_text(p_opt) + ", predicted delta " + fixed(optimum.delta_m, 3) + " m");

  // 6. Sensitivity.
  SobolOptions sobol = o.sobol;
  sobol.seed = o.seed;
  const SobolIndices indices = sobol_indices(surrogate, sobol);
  const std::vector<std::size_t> influential = influential_parameters(indices, o.influential_threshold);

  // Candidates: the best grid point of each combination of the influential parameters' levels.
  search.group_by = influential;
  search.max_results = std::max<std::size_t>(1, o.verification_candidates);
  const std::vector<GridPoint> candidates = exhaustive_search(surrogate, search);

  // Restart spread at the optimum.
  std::vector<double> restart_l;
  for (const Surrogate& s : trained.restarts) restart_l.push_back(s.predict(p_opt));
  double spread_mean = 0, spread_sd = 0;
  for (double l : restart_l) spread_mean += l;
  spread_mean /= static_cast<double>(restart_l.size());
  for (double l : restart_l) spread_sd += (l - spread_mean) * (l - spread_mean);
  spread_sd = restart_l.size() > 1 ? std::sqrt(spread_sd / double(restart_l.size() - 1)) : 0.0;

  stage_done("search_and_sensitivity");

  // 7. NLopt on the surrogate, from P_opt.
  OptimisationOptions surrogate_opt;
  surrogate_opt.l_opt_m = o.l_opt_m;
  surrogate_opt.max_evaluations = std::max<std::size_t>(1, o.surrogate_budget);
  const OptimisationResult on_surrogate = minimise_delta(
      [&](const ParameterVector& x, std::string&) { return std::optional<double>(surrogate.predict(x)); }, p_opt,
      surrogate_opt);

  stage_done("nlopt_surrogate");

  // 8. NLopt on the simulator: each evaluation one run, recorded in direct.csv (a resumed
  // tuning replays the recorded runs: BOBYQA asks for the same points in the same order).
  std::optional<OptimisationResult> direct;
  if (o.direct_budget > 0) {
    Campaign direct_campaign = campaign(o, "direct");
    std::map<std::size_t, RunResult> recorded;
    if (std::filesystem::exists(direct_campaign.files().csv)) {
      for (const RunResult& r : read_dataset(direct_campaign.files().csv, true)) recorded[r.request.index] = r;
    }
    std::vector<RunResult> direct_rows;
    std::size_t evaluation = 0;
    OptimisationOptions direct_opt;
    direct_opt.l_opt_m = o.l_opt_m;
    direct_opt.max_evaluations = o.direct_budget;
    direct = minimise_delta(
        [&](const ParameterVector& x, std::string& note) -> std::optional<double> {
          const RunRequest request{evaluation++, x, o.seed};
          RunResult result;
          const auto it = recorded.find(request.index);
          if (it != recorded.end() && it->second.request == request) {
            result = it->second;
          } else {
            std::vector<RunRequest> all_so_far;
            for (const RunResult& r : direct_rows) all_so_far.push_back(r.request);
            all_so_far.push_back(request);
            // Drop records beyond this point (another path): rewrite with what matched.
            write_dataset(direct_campaign.files().csv, direct_rows);
            recorded.clear();
            result = direct_campaign.run(all_so_far, engine, o.simulation, "direct NLopt run " +
                                         std::to_string(request.index + 1) + "/" + std::to_string(o.direct_budget)).back();
          }
          direct_rows.push_back(result);
          if (result.status == RunStatus::kOk) return result.l_m;
          note = to_string(result.status);
          return std::nullopt;
        },
        p_opt, direct_opt);
    stage_done("nlopt_direct_runs");
  }

  // 9. Verification: P_opt and the next candidates, both NLopt optima, over several seeds.
  struct Verified {
    std::string what;
    ParameterVector values;
    double predicted_l_m;
    std::optional<std::uint64_t> grid_index;
  };
  std::vector<Verified> verified;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const ParameterVector v = values_of(levels_of_grid_index(candidates[c].grid_index));
    verified.push_back({c == 0 ? "P_opt" : "candidate " + std::to_string(c + 1), v, candidates[c].l_m,
                        candidates[c].grid_index});
  }
  verified.push_back({"NLopt on the surrogate", on_surrogate.best, surrogate.predict(on_surrogate.best), std::nullopt});
  if (direct) verified.push_back({"NLopt on the simulator", direct->best, surrogate.predict(direct->best), std::nullopt});
  std::vector<RunRequest> verification_requests;
  for (const Verified& v : verified) {
    for (std::size_t s = 0; s < o.verification_seeds; ++s) {
      verification_requests.push_back({verification_requests.size(), v.values, o.seed + s});
    }
  }
  const std::vector<RunResult> verification_rows =
      campaign(o, "verification").run(verification_requests, engine, o.simulation, "verification runs");
  stage_done("verification_runs");

  nlohmann::ordered_json verification = nlohmann::ordered_json::array();
  double delta_opt_simulated = NAN;
  for (std::size_t v = 0; v < verified.size(); ++v) {
    double sum = 0;
    std::size_t measured = 0;
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (std::size_t s = 0; s < o.verification_seeds; ++s) {
      const RunResult& r = verification_rows[v * o.verification_seeds + s];
      // A plain double and a flag, not std::optional<double>: GCC 12 warns that the optional's
      // value "may be used uninitialized" here (a false -Wmaybe-uninitialized).
      const bool has_delta = r.l_m.has_value();
      const double delta = has_delta ? std::abs(*r.l_m - o.l_opt_m) : 0.0;
      runs.push_back({{"seed", r.request.seed}, {"status", to_string(r.status)},
                      {"l_m", r.l_m ? nlohmann::json(*r.l_m) : nlohmann::json()},
                      {"delta_m", has_delta ? nlohmann::json(delta) : nlohmann::json()}});
      if (has_delta && r.status == RunStatus::kOk) {
        sum += delta;
        ++measured;
      }
    }
    const double mean = measured ? sum / double(measured) : NAN;
    if (v == 0) delta_opt_simulated = mean;
    verification.push_back({{"what", verified[v].what},
                            {"parameters", vector_json(verified[v].values)},
                            {"grid_index", verified[v].grid_index ? nlohmann::json(*verified[v].grid_index) : nlohmann::json()},
                            {"l_predicted_m", verified[v].predicted_l_m},
                            {"delta_predicted_m", std::abs(verified[v].predicted_l_m - o.l_opt_m)},
                            {"delta_simulated_mean_m", measured ? nlohmann::json(mean) : nlohmann::json()},
                            {"runs_ok", measured},
                            {"runs", runs}});
  }

  // δ over the two most influential parameters, the others at P_opt (continuous, 41 x 41).
  nlohmann::json delta_map;
  {
    const std::size_t a = influential.size() > 0 ? influential[0] : 0;
    std::size_t b = influential.size() > 1 ? influential[1] : (a == 0 ? 1 : 0);
    if (influential.size() < 2) {
      for (std::size_t p = 0; p < kParameterCount; ++p) {
        if (p != a && (b == a || indices.total[p] > indices.total[b])) b = p;
      }
    }
    constexpr int kSteps = 41;
    Eigen::MatrixXd points(kSteps * kSteps, kParameterCount);
    for (int i = 0; i < kSteps; ++i) {
      for (int j = 0; j < kSteps; ++j) {
        ParameterVector v = p_opt;
        v[a] = parameters()[a].min() + (parameters()[a].max() - parameters()[a].min()) * i / (kSteps - 1);
        v[b] = parameters()[b].min() + (parameters()[b].max() - parameters()[b].min()) * j / (kSteps - 1);
        for (std::size_t p = 0; p < kParameterCount; ++p) points(i * kSteps + j, p) = v[p];
      }
    }
    const Eigen::VectorXd l = surrogate.predict_rows(points);
    std::vector<std::vector<double>> delta(kSteps, std::vector<double>(kSteps));
    for (int i = 0; i < kSteps; ++i) {
      for (int j = 0; j < kSteps; ++j) delta[i][j] = std::abs(l(i * kSteps + j) - o.l_opt_m);
    }
    delta_map = {{"x", parameters()[a].key}, {"y", parameters()[b].key},
                 {"x_range", {parameters()[a].min(), parameters()[a].max()}},
                 {"y_range", {parameters()[b].min(), parameters()[b].max()}},
                 {"delta_m", delta}, {"others", "at P_opt"}};
  }

  // 10. summary.json.
  nlohmann::ordered_json summary;
  summary["scenario"] = o.scenario_name;
  summary["l_opt_m"] = o.l_opt_m;
  summary["runs"] = {{"design", rows.size()}, {"test", test_rows.size()}, {"verification", verification_rows.size()},
                     {"direct", direct ? direct->history.size() : 0}};
  summary["design_status"] = status_counts;
  summary["l_range_m"] = std::isfinite(l_min) ? nlohmann::json(l_max - l_min) : nlohmann::json();
  summary["test_mae_m"] = test.count ? nlohmann::json(test.mae) : nlohmann::json();
  summary["test_error_variance"] = test.count ? nlohmann::json(test.variance) : nlohmann::json();
  summary["test_runs_with_l"] = test.count;
  summary["fit"] = nlohmann::json::object();
  for (const auto& [name, pair] : by_subset) summary["fit"][name] = stats_json(error_stats(pair.first, pair.second));
  summary["grid_search_s"] = grid_search_s;
  summary["grid_search_threads"] = search.threads;
  summary["p_opt"] = vector_json(p_opt);
  summary["p_opt_grid_index"] = optimum.grid_index;
  summary["l_opt_predicted_m"] = optimum.l_m;
  summary["delta_opt_predicted_m"] = optimum.delta_m;
  summary["delta_opt_simulated_m"] = std::isfinite(delta_opt_simulated) ? nlohmann::json(delta_opt_simulated) : nlohmann::json();
  summary["hidden_units"] = chosen.hidden_units;
  summary["epochs"] = chosen.best_epoch;
  summary["epochs_run"] = chosen.epochs_run;
  summary["validation_mse_m2"] = chosen.best_validation_mse * std::pow(surrogate.output_normalisation().scale, 2);
  summary["restart_spread_at_p_opt"] = {{"l_m", restart_l}, {"mean_m", spread_mean}, {"sd_m", spread_sd}};
  nlohmann::json sobol_json = nlohmann::json::array();
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    sobol_json.push_back({{"parameter", parameters()[p].key}, {"first", indices.first[p]},
                          {"first_error", indices.first_error[p]}, {"total", indices.total[p]},
                          {"total_error", indices.total_error[p]}});
  }
  summary["sensitivity"] = {{"method", "Sobol: Saltelli 2010 first order, Jansen total order, bootstrap errors"},
                            {"base_samples", sobol.base_samples}, {"bootstrap", sobol.bootstrap},
                            {"variance_m2", indices.variance_m2}, {"indices", sobol_json},
                            {"threshold", o.influential_threshold}};
  summary["influential"] = nlohmann::json::array();
  for (std::size_t p : influential) summary["influential"].push_back(parameters()[p].key);
  summary["nlopt_surrogate"] = {{"algorithm", surrogate_opt.algorithm}, {"evaluations", on_surrogate.history.size()},
                                {"stop", on_surrogate.stop_reason}, {"best", vector_json(on_surrogate.best)},
                                {"delta_predicted_m", on_surrogate.best_delta_m}};
  if (direct) {
    std::size_t failed = 0;
    for (const Evaluation& e : direct->history) failed += e.l_m ? 0 : 1;
    summary["nlopt_direct"] = {{"algorithm", "bobyqa"}, {"budget", o.direct_budget},
                               {"evaluations", direct->history.size()}, {"penalised_runs", failed},
                               {"failed_run_penalty_m", OptimisationOptions{}.failed_run_penalty_m},
                               {"stop", direct->stop_reason}, {"best", vector_json(direct->best)},
                               {"delta_simulated_m", direct->best_delta_m}};
  }
  summary["verification"] = verification;
  summary["delta_map"] = delta_map;
  stage_done("report");
  summary["campaign_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_campaign).count();
  summary["stage_wall_s"] = stage_wall_s;
  summary["train_on_collided"] = o.train_on_collided;
  write_text(o.output_dir / "summary.json", summary.dump(2) + "\n");

  // 11. report.md.
  std::ostringstream md;
  md << "# Tuning report: " << o.scenario_name << "\n\n";
  md << "The paper's pipeline (Furferi et al. 2016, Section 3) on this scenario's simulations, "
        "then verification, sensitivity and direct optimisation (issue 12). Folder: `"
     << std::filesystem::absolute(o.output_dir).string() << "`.\n\n";
  md << "| | this tuning | paper |\n|---|---|---|\n";
  md << "| design runs (status) | " << rows.size() << " (";
  bool first_status = true;
  for (const auto& [status, count] : status_counts) {
    md << (first_status ? "" : ", ") << status << " " << count;
    first_status = false;
  }
  md << ") | 80 |\n";
  md << "| l range over the design | " << (std::isfinite(l_min) ? fixed(l_max - l_min) + " m" : "n/a") << " | — |\n";
  md << "| hidden units h (by validation error) | " << chosen.hidden_units << " | 15 |\n";
  md << "| epochs (best validation error) | " << chosen.best_epoch << " of " << chosen.epochs_run << " | 74 |\n";
  md << "| test MAE over " << test.count << " new runs | " << (test.count ? fixed(test.mae) + " m" : "n/a") << " | 0.057 m |\n";
  md << "| variance of the test absolute error | " << (test.count ? fixed(test.variance, 4) + " m²" : "n/a") << " | 0.001 |\n";
  md << "| exhaustive search, " << kGridSize << " points, " << search.threads << " thread(s) | " << fixed(grid_search_s, 3)
     << " s | 14 h 33 min |\n";
  md << "| P_opt | " << vector_text(p_opt) << " | (5, 10, 0.1, 2, 1.5, 0.8, 99.5, 100.5, 16, 10) |\n";
  md << "| δ_opt predicted | " << fixed(optimum.delta_m) << " m | 0.23 m |\n";
  md << "| δ_opt simulated (mean over " << o.verification_seeds << " seeds) | "
     << (std::isfinite(delta_opt_simulated) ? fixed(delta_opt_simulated) + " m" : "n/a") << " | not done |\n";
  md << "| restarts' l at P_opt (sd over " << restart_l.size() << ") | " << fixed(spread_mean) << " ± " << fixed(spread_sd)
     << " m | — |\n\n";
  md << "l_opt = " << fixed(o.l_opt_m) << " m (eq. 22). Runs with status `collided` measured l and "
     << (o.train_on_collided ? "enter training like `ok` runs (l is what the run did; a collision means a small l, "
                               "which δ already penalises)"
                             : "are left out of training")
     << "; `no_passage` and `failed` runs have no l and are left out. In verification and in NLopt on the "
        "simulator only `ok` runs count (a collided or failed run scores the stated penalty, "
     << fixed(OptimisationOptions{}.failed_run_penalty_m, 1) << " m).\n\n";
  md << "## Verification\n\n| what | parameters | δ predicted [m] | δ simulated, mean of ok runs [m] | ok runs |\n|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < verification.size(); ++i) {
    const auto& v = verification[i];
    md << "| " << v["what"].get<std::string>() << " | " << vector_text(verified[i].values) << " | "
       << fixed(v["delta_predicted_m"].get<double>()) << " | "
       << (v["delta_simulated_mean_m"].is_number() ? fixed(v["delta_simulated_mean_m"].get<double>()) : "n/a") << " | "
       << v["runs_ok"].get<std::size_t>() << "/" << o.verification_seeds << " |\n";
  }
  md << "\n## Sensitivity (Sobol indices of l on the surrogate, ± bootstrap sd)\n\n| parameter | first order | total order |\n|---|---|---|\n";
  for (std::size_t p = 0; p < kParameterCount; ++p) {
    md << "| " << parameters()[p].key << " | " << fixed(indices.first[p]) << " ± " << fixed(indices.first_error[p])
       << " | " << fixed(indices.total[p]) << " ± " << fixed(indices.total_error[p]) << " |\n";
  }
  md << "\nInfluential (total order ≥ " << o.influential_threshold << "):";
  for (std::size_t p : influential) md << " " << parameters()[p].key;
  md << ". The verification candidates differ from each other in at least one of them.\n\n";
  md << "## Direct optimisation (NLopt BOBYQA on Table 3's continuous ranges)\n\n";
  md << "- on the surrogate: " << on_surrogate.history.size() << " evaluations (" << on_surrogate.stop_reason
     << "), δ predicted " << fixed(on_surrogate.best_delta_m) << " m at " << vector_text(on_surrogate.best) << "\n";
  if (direct) {
    md << "- on the simulator: " << direct->history.size() << " runs of a budget of " << o.direct_budget << " ("
       << direct->stop_reason << "), best δ simulated " << fixed(direct->best_delta_m) << " m at "
       << vector_text(direct->best) << "\n";
  } else {
    md << "- on the simulator: skipped (budget 0)\n";
  }
  md << "\n## Wall time\n\n| stage | s |\n|---|---|\n";
  for (const auto& [stage, seconds] : stage_wall_s.items()) md << "| " << stage << " | " << fixed(seconds.get<double>(), 1) << " |\n";
  md << "| whole tuning (before the plots) | " << fixed(summary["campaign_wall_s"].get<double>(), 1) << " |\n";
  md << "\n## Plots\n\n";
  for (const auto& [file, caption] : std::vector<std::pair<std::string, std::string>>{
           {"fit.png", "Predicted against simulated l for training, validation, the split's test part and the test runs, with R (the paper's Figure 5)"},
           {"training_curve.png", "Training and validation error per epoch of the chosen network"},
           {"sensitivity.png", "Sobol first- and total-order indices with their bootstrap error"},
           {"delta_map.png", "Predicted δ over the two most influential parameters, the others at P_opt"}}) {
    md << "![" << caption << "](" << file << ")\n\n*" << caption << ".*\n\n";
  }
  write_text(o.output_dir / "report.md", md.str());

  // 12. Plots (python3 + matplotlib).
  if (o.plots && !run_plot_script("plot_tuning.py", {o.output_dir.string()})) {
    say("the plots could not be drawn (ann_tuner/plot_tuning.py)");
  }
  say("report: " + (o.output_dir / "report.md").string());
  return summary;
}

}  // namespace shoal::ann_tuner
