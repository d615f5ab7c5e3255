#include "shoal/ann_tuner/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

#include "shoal/ann_tuner/dataset.hpp"
#include "shoal/ann_tuner/input_error.hpp"

namespace shoal::ann_tuner {
namespace {

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts(1);
  for (const char c : text) {
    if (c == separator) {
      parts.emplace_back();
    } else {
      parts.back() += c;
    }
  }
  return parts;
}

std::string trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

std::string cell(const nlohmann::json& value) {
  if (value.is_null()) return {};
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_string()) return value.get<std::string>();
  return value.dump();  // numbers: the shortest text that reads back to the same double
}

void flatten(const nlohmann::json& value, const std::string& name, std::map<std::string, std::string>& out) {
  if (value.is_object()) {
    for (const auto& [key, item] : value.items()) flatten(item, name.empty() ? key : name + "." + key, out);
  } else if (value.is_array()) {
    const bool scalars = std::none_of(value.begin(), value.end(),
                                      [](const nlohmann::json& v) { return v.is_object() || v.is_array(); });
    if (scalars) {
      std::string text = "[";
      for (std::size_t i = 0; i < value.size(); ++i) text += (i ? ";" : "") + cell(value[i]);
      out[name] = text + "]";
    } else {
      for (std::size_t i = 0; i < value.size(); ++i) flatten(value[i], name + "." + std::to_string(i), out);
    }
  } else {
    out[name] = cell(value);
  }
}

// Student's t at 0.975 for df = 1 … 30; 1.96 beyond.
double t_975(std::size_t df) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  return df >= 1 && df <= 30 ? table[df - 1] : 1.96;
}

std::string number_text(double v) {
  std::ostringstream out;
  out << std::setprecision(10) << v;
  return out.str();
}

const std::vector<std::string>& fixed_columns_after_grids() {
  static const std::vector<std::string> columns{"seed", "status", "reason"};
  return columns;
}

// run, the grid keys, then the fixed columns: what precedes the metrics in results.csv.
std::size_t leading_columns(std::size_t grids) { return 1 + grids + fixed_columns_after_grids().size(); }

// The row's cells in the order of columns (a missing cell is empty).
std::vector<std::string> cells_of(const std::vector<std::string>& columns, const std::map<std::string, std::string>& row) {
  std::vector<std::string> cells;
  for (const std::string& c : columns) {
    const auto it = row.find(c);
    cells.push_back(it == row.end() ? std::string() : it->second);
  }
  return cells;
}

std::vector<std::string> results_columns(const std::vector<SweepGrid>& grids, const std::set<std::string>& metrics) {
  std::vector<std::string> columns{"run"};
  for (const SweepGrid& g : grids) columns.push_back(g.key);
  for (const std::string& c : fixed_columns_after_grids()) columns.push_back(c);
  columns.insert(columns.end(), metrics.begin(), metrics.end());
  return columns;
}

nlohmann::json plan_json(const SweepOptions& o) {
  nlohmann::json grids = nlohmann::json::array();
  for (const SweepGrid& g : o.grids) grids.push_back({{"key", g.key}, {"values", g.values}});
  nlohmann::json plan{{"scenario", o.simulation.scenario.string()},
                      {"mode", o.simulation.mode},
                      {"sets", o.simulation.sets},
                      {"grids", grids},
                      {"seeds", o.seeds},
                      {"first_seed", o.first_seed}};
  if (!o.plan_extra.is_null()) plan["extra"] = o.plan_extra;  // sweeps' sweep.json stays as it was
  return plan;
}

}  // namespace

std::optional<double> number_of(const std::string& text) {
  if (text == "true") return 1.0;
  if (text == "false") return 0.0;
  if (text.empty()) return std::nullopt;
  std::size_t used = 0;
  try {
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

SweepGrid parse_grid(const std::string& text) {
  const auto eq = text.find('=');
  SweepGrid grid;
  grid.key = trimmed(text.substr(0, eq));
  if (eq == std::string::npos || grid.key.empty()) {
    throw InputError("--grid '" + text + "': expected KEY=V1,V2,... (a scenario key, then its values)");
  }
  const std::string values = trimmed(text.substr(eq + 1));
  // Lists hold commas: once a value is a YAML list, values are separated by ';'.
  const char separator = values.find('[') != std::string::npos ? ';' : ',';
  for (const std::string& v : split(values, separator)) {
    const std::string value = trimmed(v);
    if (value.empty()) throw InputError("--grid '" + text + "': an empty value for " + grid.key);
    grid.values.push_back(value);
  }
  return grid;
}

std::vector<SweepRun> sweep_runs(const std::vector<SweepGrid>& grids, int seeds, std::uint64_t first_seed) {
  std::size_t points = 1;
  for (const SweepGrid& g : grids) points *= g.values.size();
  std::vector<SweepRun> runs;
  for (std::size_t p = 0; p < points; ++p) {
    std::vector<std::string> values(grids.size());
    std::size_t rest = p;
    for (std::size_t g = grids.size(); g-- > 0;) {
      values[g] = grids[g].values[rest % grids[g].values.size()];
      rest /= grids[g].values.size();
    }
    for (int s = 0; s < seeds; ++s) {
      runs.push_back({.index = runs.size(), .values = values, .seed = first_seed + static_cast<std::uint64_t>(s)});
    }
  }
  return runs;
}

std::vector<std::string> grid_sets(const std::vector<SweepGrid>& grids, const SweepRun& run) {
  std::vector<std::string> sets;
  for (std::size_t g = 0; g < grids.size(); ++g) sets.push_back(grids[g].key + "=" + run.values[g]);
  return sets;
}

std::map<std::string, std::string> flatten_metrics(const nlohmann::json& metrics) {
  std::map<std::string, std::string> out;
  flatten(metrics, "", out);
  return out;
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) line += ',';
    const std::string& c = cells[i];
    if (c.find_first_of(",\"\n") == std::string::npos) {
      line += c;
      continue;
    }
    line += '"';
    for (const char ch : c) line += ch == '"' ? std::string("\"\"") : std::string(1, ch == '\n' ? ' ' : ch);
    line += '"';
  }
  return line + "\n";
}

Table read_table(const std::filesystem::path& file, bool allow_torn_tail) {
  Table table;
  if (!std::filesystem::exists(file)) return table;
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto end = text.rfind('\n');
  const std::size_t complete = end == std::string::npos ? 0 : end + 1;
  if (complete != text.size()) {
    if (!allow_torn_tail) throw InputError(file.string() + ": the last line has no end");
    std::filesystem::resize_file(file, complete);
    text.resize(complete);
  }
  std::istringstream lines(text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const std::string where = file.string() + ":" + std::to_string(number);
    std::vector<std::string> fields = split_csv_line(line, where);
    if (number == 1) {
      table.columns = std::move(fields);
      continue;
    }
    if (fields.size() != table.columns.size()) {
      throw InputError(where + ": " + std::to_string(fields.size()) + " fields, the header has " +
                       std::to_string(table.columns.size()));
    }
    std::map<std::string, std::string>& row = table.rows.emplace_back();
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (!fields[i].empty()) row[table.columns[i]] = std::move(fields[i]);
    }
  }
  return table;
}

void write_table(const std::filesystem::path& file, const Table& table) {
  std::string text = csv_line(table.columns);
  for (const auto& row : table.rows) text += csv_line(cells_of(table.columns, row));
  write_atomically(file, text);
}

Table summarise(const std::vector<SweepGrid>& grids, const std::vector<SweepRun>& plan, const Table& results) {
  const std::set<std::string> own{results.columns.begin(),
                                  results.columns.begin() + static_cast<std::ptrdiff_t>(std::min(
                                                                results.columns.size(), leading_columns(grids.size())))};
  // Rows by run index, grouped by grid point in plan order.
  std::map<std::size_t, const std::map<std::string, std::string>*> by_run;
  for (const auto& row : results.rows) {
    const auto it = row.find("run");
    if (it != row.end()) by_run[std::stoul(it->second)] = &row;
  }
  std::vector<std::string> metrics;
  for (const std::string& c : results.columns) {
    if (own.count(c)) continue;
    const bool numeric = std::any_of(results.rows.begin(), results.rows.end(), [&](const auto& row) {
      const auto it = row.find(c);
      return it != row.end() && number_of(it->second);
    });
    if (numeric) metrics.push_back(c);
  }
  Table summary;
  for (const SweepGrid& g : grids) summary.columns.push_back(g.key);
  summary.columns.insert(summary.columns.end(), {"runs", "ok"});
  for (const std::string& m : metrics) summary.columns.insert(summary.columns.end(), {m + ".mean", m + ".ci95", m + ".n"});

  for (std::size_t first = 0; first < plan.size();) {
    std::size_t last = first;
    while (last < plan.size() && plan[last].values == plan[first].values) ++last;
    std::map<std::string, std::string>& out = summary.rows.emplace_back();
    for (std::size_t g = 0; g < grids.size(); ++g) out[grids[g].key] = plan[first].values[g];
    std::size_t runs = 0, ok = 0;
    std::map<std::string, std::vector<double>> values;
    for (std::size_t r = first; r < last; ++r) {
      const auto it = by_run.find(plan[r].index);
      if (it == by_run.end()) continue;
      ++runs;
      const auto status = it->second->find("status");
      if (status != it->second->end() && status->second == "ok") ++ok;
      for (const std::string& m : metrics) {
        const auto v = it->second->find(m);
        if (v == it->second->end()) continue;
        if (const auto x = number_of(v->second)) values[m].push_back(*x);
      }
    }
    out["runs"] = std::to_string(runs);
    out["ok"] = std::to_string(ok);
    for (const auto& [m, xs] : values) {
      const double n = static_cast<double>(xs.size());
      double mean = 0.0;
      for (double x : xs) mean += x;
      mean /= n;
      out[m + ".mean"] = number_text(mean);
      out[m + ".n"] = std::to_string(xs.size());
      if (xs.size() >= 2) {
        double ss = 0.0;
        for (double x : xs) ss += (x - mean) * (x - mean);
        out[m + ".ci95"] = number_text(t_975(xs.size() - 1) * std::sqrt(ss / (n - 1.0)) / std::sqrt(n));
      }
    }
    first = last;
  }
  return summary;
}

Table run_sweep(const SweepOptions& o, RunEngine& engine) {
  std::filesystem::create_directories(o.dir / "runs");
  const std::filesystem::path plan_file = o.dir / "sweep.json";
  const nlohmann::json plan_text = plan_json(o);
  if (std::filesystem::exists(plan_file)) {
    std::ifstream in(plan_file);
    const nlohmann::json existing = nlohmann::json::parse(in, nullptr, false);
    if (existing != plan_text) {
      throw InputError(o.dir.string() + " holds another sweep (its sweep.json differs): choose another --id");
    }
  } else {
    write_atomically(plan_file, plan_text.dump(2) + "\n");
  }

  const std::vector<SweepRun> plan = sweep_runs(o.grids, o.seeds, o.first_seed);
  const std::filesystem::path results_file = o.dir / "results.csv";
  Table results = read_table(results_file, /*allow_torn_tail=*/true);
  std::set<std::string> metric_columns;
  std::set<std::size_t> done;
  for (const auto& row : results.rows) {
    if (!row.count("run")) throw InputError(results_file.string() + ": a row without its run index");
    const std::size_t index = std::stoul(row.at("run"));
    bool same = index < plan.size() && row.count("seed") && row.at("seed") == std::to_string(plan[index].seed);
    for (std::size_t g = 0; same && g < o.grids.size(); ++g) {
      const auto it = row.find(o.grids[g].key);
      same = it != row.end() && it->second == plan[index].values[g];
    }
    if (!same) throw InputError(results_file.string() + ": run " + row.at("run") + " is not this sweep's");
    done.insert(index);
  }
  for (std::size_t c = std::min(leading_columns(o.grids.size()), results.columns.size()); c < results.columns.size();
       ++c) {
    metric_columns.insert(results.columns[c]);
  }
  if (results.columns.empty()) {
    results.columns = results_columns(o.grids, metric_columns);
    write_table(results_file, results);
  }

  std::vector<RunJob> jobs;
  for (const SweepRun& run : plan) {
    if (done.count(run.index)) continue;
    const std::filesystem::path folder = o.dir / "runs" / run_folder_name(run.index);
    jobs.push_back(
        {.index = run.index, .folder = folder, .argv = o.simulation.argv(run.seed, o.sets_of ? o.sets_of(run) : grid_sets(o.grids, run), folder)});
  }

  ProgressBar bar(o.label + " " + o.dir.filename().string(), plan.size(), done.size(), "shoal");
  engine.run(
      jobs,
      [&](const RunJob& job) {
        prepare_run_folder(o.simulation.shoal_binary, o.simulation.mode, job.folder);
        append_line(o.dir / "runs.log", "start " + std::to_string(job.index) + "\n", false);
      },
      [&](const RunJob& job, int wait_status) {
        const SweepRun& run = plan[job.index];
        RunRequest request;
        request.index = run.index;
        request.seed = run.seed;
        const RunResult outcome = collect_run(request, job.folder, wait_status);
        std::map<std::string, std::string> row;
        if (const auto folder = find_run_folder(job.folder)) {
          std::ifstream in(*folder / "metrics.json");
          const nlohmann::json metrics = nlohmann::json::parse(in, nullptr, false);
          if (metrics.is_object()) row = flatten_metrics(metrics);
        }
        if (!o.simulation.keep_records) prune_run_records(job.folder);
        const bool widened = std::any_of(row.begin(), row.end(), [&](const auto& kv) {
          return !metric_columns.count(kv.first);
        });
        for (const auto& [key, value] : row) metric_columns.insert(key);
        row["run"] = std::to_string(run.index);
        for (std::size_t g = 0; g < o.grids.size(); ++g) row[o.grids[g].key] = run.values[g];
        row["seed"] = std::to_string(run.seed);
        row["status"] = to_string(outcome.status);
        row["reason"] = outcome.reason;
        results.rows.push_back(row);
        if (widened) {
          results.columns = results_columns(o.grids, metric_columns);
          write_table(results_file, results);
        } else {
          append_line(results_file, csv_line(cells_of(results.columns, row)), true);
        }
        append_line(o.dir / "runs.log",
                    "done " + std::to_string(run.index) + " " + to_string(outcome.status) + "\n", false);
        bar.finished(outcome.status == RunStatus::kOk);
      });
  bar.done();

  // results.csv by run index, and the summary.
  std::sort(results.rows.begin(), results.rows.end(),
            [](const auto& a, const auto& b) { return std::stoul(a.at("run")) < std::stoul(b.at("run")); });
  write_table(results_file, results);
  write_table(o.dir / "summary.csv", summarise(o.grids, plan, results));
  if (o.plots) {
    std::vector<std::string> args{o.dir.string()};
    args.insert(args.end(), o.plot_metrics.begin(), o.plot_metrics.end());
    if (!run_plot_script("plot_sweep.py", args)) std::cerr << "shoal: the sweep's plots could not be drawn\n";
  }
  return results;
}

}  // namespace shoal::ann_tuner
