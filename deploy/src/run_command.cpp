// `shoal run SCENARIO` (issue 6): one whole mission — a run folder, every process of the
// scenario through a deployment manifest (or the in-process engine), progress on the console,
// teardown, the manifest completed, metrics and the report. `shoal report RUN_DIR` rebuilds
// metrics, report and plots from the records; `shoal demo` is `shoal run` of the paper
// scenario.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/python_script.hpp"
#include "shoal/common/run_folder.hpp"
#include "shoal/common/run_recorder.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/common/scenario_warnings.hpp"
#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/inprocess_engine.hpp"
#include "shoal/deploy/launcher_state.hpp"
#include "shoal/deploy/process_faults.hpp"

namespace shoal::deploy {
namespace {

std::string progress_line(const nlohmann::json& p, double duration_s) {
  std::ostringstream line;
  line.setf(std::ios::fixed);
  line.precision(1);
  const double t_s = p.value("t", 0.0);
  const double rtf = p.value("real_time_factor", 0.0);
  line << "t " << t_s << " / " << duration_s << " s   ";
  // Before the first ticks there is no pace to show (issue 34, friction 6: it read "0.0x").
  if (rtf > 0.0) {
    line << rtf << "x real time";
  } else {
    line << "starting";
  }
  // What is left at the pace so far (the real-time factor is the run's mean since tick 0).
  if (rtf > 0.0 && t_s < duration_s) {
    const long eta_s = std::lround((duration_s - t_s) / rtf);
    line << "   ETA ";
    if (eta_s >= 60) line << eta_s / 60 << " min ";
    line << eta_s % 60 << " s";
  }
  line.precision(2);
  if (p.contains("min_clearance_m") && p["min_clearance_m"].is_number()) {
    line << "   object clearance so far " << p["min_clearance_m"].get<double>() << " m";
  }
  return line.str();
}

// Prints progress.json every half second until stopped: one rewritten line on a terminal, a
// line every 10 simulated seconds otherwise (logs).
class ProgressPrinter {
 public:
  ProgressPrinter(std::filesystem::path run_dir, double duration_s)
      : run_dir_(std::move(run_dir)), duration_s_(duration_s), tty_(::isatty(STDERR_FILENO) == 1) {
    thread_ = std::thread([this] { loop(); });
  }
  ~ProgressPrinter() { stop(); }
  void stop() {
    if (!thread_.joinable()) return;
    stop_ = true;
    thread_.join();
    if (tty_ && printed_) std::cerr << std::endl;
  }

 private:
  void loop() {
    double printed_t = -1e9;
    for (int slice = 0; !stop_; ++slice) {
      // Short slices so stop() returns at once (the run's wall time is taken after it).
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (slice % 25 != 0) continue;
      std::ifstream in(run_dir_ / "progress.json");
      if (!in) continue;
      const nlohmann::json p = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
      if (p.is_discarded()) continue;
      const double t = p.value("t", 0.0);
      if (tty_) {
        std::cerr << "\r\033[K" << progress_line(p, duration_s_) << std::flush;
        printed_ = true;
      } else if (t >= printed_t + 10.0) {
        std::cerr << "shoal: " << progress_line(p, duration_s_) << std::endl;
        printed_t = t;
      }
    }
  }

  std::filesystem::path run_dir_;
  double duration_s_;
  bool tty_;
  bool printed_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// The death policies: an agent that dies before the run's end under end_run
// (run.on_vehicle_death, run.on_rosv_death) ends the run, and so does physics or the channel
// dying, always — the swarm has no clock without physics and no acoustic channel without comms,
// so `continue` would only leave every process waiting for the watchdog (issue 15: 60 s). The
// observer runs on the supervisor's thread, so it only notes why and asks for the teardown with
// SIGTERM to this process, which the supervisor handles like a user's Ctrl-C (request_stop is
// not reachable from here).
class DeathPolicyObserver final : public ExitObserver {
 public:
  DeathPolicyObserver(const Scenario& scenario, std::shared_ptr<std::string> ended_by)
      : vehicle_(scenario.run.on_vehicle_death), rosv_(scenario.run.on_rosv_death), ended_by_(std::move(ended_by)) {}
  void on_exit(const InstanceExit& exit) override {
    if (exit.during_teardown || (exit.exit_code && *exit.exit_code == 0) || !ended_by_->empty()) return;
    const std::string rule = policy_of(exit.instance);
    if (rule.empty()) return;
    *ended_by_ = exit.instance + " " + exit.describe() + " (" + rule + ")";
    std::cerr << "shoal: " << *ended_by_ << ": ending the run" << std::endl;
    ::kill(::getpid(), SIGTERM);
  }

  // The rule that ends the run when `instance` dies, or "" when the run goes on without it.
  std::string policy_of(const std::string& instance) const {
    if (instance == "physics" || instance == "comms") return "the swarm cannot run without " + instance;
    if (instance == "rosv" && rosv_ == DeathPolicy::kEndRun) return "run.on_rosv_death: end_run";
    if (vehicle_index(instance) && vehicle_ == DeathPolicy::kEndRun) return "run.on_vehicle_death: end_run";
    return "";
  }

 private:
  DeathPolicy vehicle_, rosv_;
  std::shared_ptr<std::string> ended_by_;
};

std::filesystem::path report_script(const std::filesystem::path& source_dir) {
  return source_dir / "deploy" / "report" / "shoal_report.py";
}

// Runs the report tool on a run folder (without its plots when !plots); returns its exit code.
int run_report_tool(const std::filesystem::path& source_dir, const std::filesystem::path& run_dir,
                    bool plots = true) {
  const std::filesystem::path script = report_script(source_dir);
  if (!std::filesystem::exists(script)) {
    std::cerr << "shoal: no report tool at " << script.string() << std::endl;
    return 1;
  }
  // It dies with its `shoal run`: a campaign that kills its runs leaves no report behind
  // (integration.tune_campaign saw one outlive a SIGKILLed tuning).
  std::vector<std::string> args;
  if (!plots) args.emplace_back("--no-plots");
  args.push_back(run_dir.string());
  return run_python_script(script, args);
}


// The instances of one mission: the channel, the ROSV, one agent per vehicle, and physics.
std::vector<std::string> mission_instances(const Scenario& scenario) {
  std::vector<std::string> names{"comms", "rosv"};
  for (int i = 0; i < scenario.vehicles.count; ++i) names.push_back(vehicle_node(i));
  names.emplace_back("physics");
  return names;
}

// A placement may place only the mission's instances: checked before the run folder is made.
void check_placement(const HostPlacement& placement, const std::vector<std::string>& names) {
  for (std::size_t i = 0; i < placement.place.size(); ++i) {
    const std::string& instance = placement.place[i].first;
    if (std::find(names.begin(), names.end(), instance) != names.end()) continue;
    std::string known;
    for (const auto& name : names) known += (known.empty() ? "" : ", ") + name;
    throw ConfigError({.file = placement.file.string(), .line = placement.place_lines[i], .key = "place." + instance,
                       .value = instance, .problem = "is not an instance of this mission", .allowed = known,
                       .set_origin = {}});
  }
}

// The deployment manifest of one mission (mission_instances); physics leads (its start gate
// waits for every other process's Ready); with a placement, its hosts and each instance's host.
std::string mission_manifest(const Scenario& scenario, const std::filesystem::path& scenario_file,
                             const std::optional<HostPlacement>& placement) {
  const std::vector<std::string> names = mission_instances(scenario);
  std::map<std::string, std::string> host_of;  // a placement the caller has checked (check_placement)
  if (placement) host_of.insert(placement->place.begin(), placement->place.end());

  std::ostringstream m;
  const std::string common = "--scenario, \"" + scenario_file.string() + "\", --watchdog-s, \"" +
                             std::to_string(scenario.run.watchdog_s) + "\"";
  m << "# The processes of one shoal mission, written by `shoal run` (issue 6). Instance names are\n"
       "# the channel's node names, which physics's start gate waits for.\n";
  if (placement) {
    YAML::Emitter hosts;
    hosts << YAML::BeginMap << YAML::Key << "hosts" << YAML::Value << YAML::BeginSeq;
    for (const HostSpec& host : placement->hosts) {
      hosts << YAML::BeginMap << YAML::Key << "name" << YAML::Value << host.name << YAML::Key << "address"
            << YAML::Value << host.address << YAML::Key << "exec" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const ManifestText& word : host.exec) hosts << YAML::DoubleQuoted << word.text;
      hosts << YAML::EndSeq << YAML::EndMap;
    }
    hosts << YAML::EndSeq << YAML::Key << "launcher_host" << YAML::Value << placement->launcher_host << YAML::EndMap;
    m << "# Placed on hosts by " << placement->file.string() << " (shoal run --hosts).\n" << hosts.c_str() << "\n";
  }
  m << "services:\n";
  for (const std::string& name : names) {
    const bool vehicle = vehicle_index(name).has_value();
    const std::string binary = vehicle ? "shoal-vehicle" : "shoal-" + name;
    m << "  - name: " << name << "\n    binary: " << binary << "\n    args: [";
    if (vehicle) m << "--id, \"" << *vehicle_index(name) + 1 << "\", ";
    m << common << "]\n    order: " << (name == "physics" ? 1 : 0) << "\n";
    if (const auto it = host_of.find(name); it != host_of.end()) m << "    host: " << it->second << "\n";
  }
  return m.str();
}

// The object in file, or an empty one where the file is missing or is not an object (progress.json
// before physics' first tick, metrics.json when the report failed): value() applies either way.
nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return nlohmann::json::object();
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() ? j : nlohmann::json::object();
}

// The launcher's own faults.csv row when a death ended the run, after physics (the file's
// writer) has gone: at the tick progress.json last said.
void record_run_end(const std::filesystem::path& run_dir, const std::string& why) {
  const nlohmann::json progress = read_json(run_dir / "progress.json");
  const auto faults = run_dir / "faults.csv";
  const bool fresh = !std::filesystem::exists(faults);
  std::ofstream out(faults, std::ios::app);
  if (fresh) out << "k,t,source,kind,subject,description\n";
  std::string description;
  append_csv_cell(description, why);
  out << progress.value("k", 0) << ',' << progress.value("t", 0.0) << ",launcher,run_ended,"
      << why.substr(0, why.find(' ')) << ',' << description << '\n';
  if (!out) std::cerr << "shoal: cannot append to " << faults.string() << std::endl;
}


struct RunCommandOptions {
  std::filesystem::path scenario;
  std::string mode;  // empty: the scenario's run.mode
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
  std::filesystem::path runs_dir = "runs";
  bool report = true;
  bool plots = true;  // --no-plots: metrics and report only (campaigns, issue 12)
  bool secure = false;  // --secure: DDS Security, one identity per process (docs/security.md)
  std::filesystem::path hosts;  // --hosts: a placement file (manifest.hpp, HostPlacement)
  std::optional<std::uint32_t> domain;  // --domain: the run's DDS domain, known before it starts
  std::vector<std::string> argv;
};

int run_mission(const RunCommandOptions& options, const std::vector<ExitObserverFactory>& observers) {
  const auto launched = std::chrono::steady_clock::now();
  std::vector<std::string> overrides = options.sets;
  if (!options.mode.empty()) overrides.push_back("run.mode=" + options.mode);
  if (options.seed) overrides.push_back("seed=" + std::to_string(*options.seed));
  const Scenario scenario = load_scenario(options.scenario, overrides);  // ConfigError → exit 2
  for (const std::string& warning : scenario_warnings(scenario)) std::cerr << "shoal: warning: " << warning << std::endl;
  require_folder("--runs-dir", options.runs_dir);
  if (options.secure && scenario.run.mode == RunMode::kInprocess) {
    throw UsageError("--secure: an inprocess run has no DDS to secure; use --mode lockstep or realtime");
  }
  // The scenario's default (run.secure) or the flag; an inprocess run has nothing to secure.
  const bool secure = options.secure || (scenario.run.secure && scenario.run.mode != RunMode::kInprocess);
  if (scenario.run.secure && scenario.run.mode == RunMode::kInprocess) {
    std::cerr << "shoal: run.secure: an inprocess run has no DDS to secure; running without" << std::endl;
  }

  // --domain N: taken like an allocated id (the same lock), before anything is made, so an
  // observer can join the domain before tick 0 and no other run gets it meanwhile.
  std::optional<DomainLease> lease;
  if (options.domain) {
    if (scenario.run.mode == RunMode::kInprocess) {
      throw UsageError("--domain: an inprocess run has no DDS domain; use --mode lockstep or realtime");
    }
    try {
      lease.emplace(lease_domain(*options.domain));
    } catch (const std::runtime_error& e) {
      throw UsageError(std::string("--domain: ") + e.what());
    }
  }

  std::optional<HostPlacement> placement;
  if (!options.hosts.empty()) {
    if (scenario.run.mode == RunMode::kInprocess) {
      throw UsageError("--hosts: an inprocess run is one process; use --mode lockstep or realtime");
    }
    placement = load_host_placement(options.hosts);  // ConfigError → exit 2
    check_placement(*placement, mission_instances(scenario));
  }

  RunFolder folder = RunFolder::create(options.runs_dir, scenario.name, scenario.seed, options.argv);
  const std::filesystem::path run_dir = std::filesystem::absolute(folder.path());
  const std::filesystem::path scenario_file = run_dir / "scenario.yaml";
  write_file_atomically(scenario_file, dump_scenario(scenario));
  folder.manifest()["mode"] = std::string(to_string(scenario.run.mode));
  folder.manifest()["scenario_file"] = std::filesystem::absolute(options.scenario).string();
  // eq. 22 per obstacle, computed once here (l_opt_m): the report reads it, never recomputes it
  nlohmann::json l_opt = nlohmann::json::array();
  for (std::size_t j = 0; j < scenario.obstacles.size(); ++j) l_opt.push_back(l_opt_m(scenario, j));
  folder.manifest()["l_opt_m"] = l_opt;
  folder.save();
  std::cerr << "shoal: run " << scenario.name << " (" << to_string(scenario.run.mode) << ", seed " << scenario.seed
            << ", " << scenario.run.duration_s << " s simulated) in " << run_dir.string() << std::endl;

  const auto started = std::chrono::steady_clock::now();
  bool completed = false;
  if (scenario.run.mode == RunMode::kInprocess) {
    ProgressPrinter printer(run_dir, scenario.run.duration_s);
    InprocessOptions engine;
    engine.run_dir = run_dir;
    try {
      run_inprocess(scenario, engine);
      completed = true;
    } catch (const std::exception& e) {
      printer.stop();
      std::cerr << "shoal: the run failed: " << e.what() << std::endl;
      folder.manifest()["error"] = e.what();
    }
  } else {
    // The run's domain, held until the end (so a second run beside it takes another).
    if (!lease) lease.emplace(allocate_domain());
    folder.manifest()["domain_id"] = lease->id();
    const std::filesystem::path manifest_file = run_dir / "mission.yaml";
    write_file_atomically(manifest_file, mission_manifest(scenario, scenario_file, placement));
    folder.save();

    UpOptions up;
    if (secure) {
      up.security_dir = make_identities(run_dir, lease->id(), scenario.vehicles.count);
      folder.manifest()["secure"] = true;
      folder.save();
    }
    up.manifest.manifest = manifest_file;
    up.manifest.run_dir = run_dir;
    up.manifest.domain_id = static_cast<int>(lease->id());
    up.manifest.seed = scenario.seed;
    ProgressPrinter printer(run_dir, scenario.run.duration_s);
    ProcessFaultInjector process_faults(scenario, run_dir);
    auto ended_by = std::make_shared<std::string>();
    std::vector<ExitObserverFactory> with_policy = observers;
    with_policy.push_back([&scenario, ended_by](const UpSession&) -> std::unique_ptr<ExitObserver> {
      return std::make_unique<DeathPolicyObserver>(scenario, ended_by);
    });
    // Every child holds the domain's lock too: it stays taken until the last of them has gone.
    lease->share_with_children(true);
    const int up_code = run_up(up, with_policy);
    lease->share_with_children(false);
    process_faults.stop();
    printer.stop();
    const LauncherState state = read_launcher_state(launcher_state_path(run_dir));
    nlohmann::json processes = nlohmann::json::array();
    for (const InstanceRecord& instance : state.instances) {
      processes.push_back({{"name", instance.name},
                           {"status", status_text(instance)},
                           {"exit_code", instance.exit_code ? nlohmann::json(*instance.exit_code) : nlohmann::json()},
                           {"signal", instance.signal ? nlohmann::json(*instance.signal) : nlohmann::json()},
                           {"started_at", instance.started_at ? nlohmann::json(*instance.started_at) : nlohmann::json()},
                           {"ended_at", instance.ended_at ? nlohmann::json(*instance.ended_at) : nlohmann::json()}});
      if (instance.name == "physics") completed = instance.exit_code && *instance.exit_code == 0;
    }
    folder.manifest()["processes"] = processes;
    folder.manifest()["launcher_exit_code"] = up_code;
    if (!ended_by->empty()) {
      folder.manifest()["ended_by"] = *ended_by;
      completed = false;
      record_run_end(run_dir, *ended_by);
    }
    if (!completed) std::cerr << "shoal: physics did not reach the last tick; see " << (run_dir / "logs").string() << std::endl;
  }
  const auto ended = std::chrono::steady_clock::now();
  const double wall_s = std::chrono::duration<double>(ended - started).count();
  const nlohmann::json progress = read_json(run_dir / "progress.json");
  // wall_time_s is the swarm's (processes or engine, start to end); set-up before it (the
  // scenario, the run folder, the identities) and the report after it are timed apart.
  folder.manifest()["wall_time_s"] = wall_s;
  folder.manifest()["setup_wall_s"] = std::chrono::duration<double>(started - launched).count();
  folder.manifest()["simulated_s"] = progress.value("t", 0.0);
  folder.manifest()["real_time_factor"] = progress.value("t", 0.0) / std::max(wall_s, 1e-9);
  folder.manifest()["completed"] = completed;
  // The swarm is done: the report written now and a later `shoal report` read the same manifest
  // (its end time included); only success waits for the report.
  folder.manifest()["finished"] = true;
  folder.manifest()["ended"] = utc_now_iso8601();
  folder.save();

  bool success = false;
  int report_code = 0;
  if (options.report) {
    std::cerr << "shoal: writing the report (metrics.json, report.md" << (options.plots ? ", plots" : "")
              << "; about 6 s for a 420 s run)" << std::endl;
    const auto report_started = std::chrono::steady_clock::now();
    report_code = run_report_tool(default_source_dir(), run_dir, options.plots);
    folder.manifest()["report_wall_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - report_started).count();
    const nlohmann::json metrics = read_json(run_dir / "metrics.json");
    success = report_code == 0 && completed && metrics.value("success", false);
    if (!metrics.empty()) {
      std::cerr << "shoal: success: " << (success ? "true" : "false");
      // a number, or n/a where the report could not give one (null)
      const auto number = [&metrics](const char* key) {
        std::ostringstream text;
        if (metrics.contains(key) && metrics[key].is_number()) {
          text << metrics[key].get<double>() << " m";
        } else {
          text << "n/a";
        }
        return text.str();
      };
      if (metrics.contains("l") && metrics["l"].is_number()) {
        std::cerr << "   l = " << number("l") << ", l_opt = " << number("l_opt") << ", delta = " << number("delta");
      }
      std::cerr << std::endl;
      if (metrics.contains("failure_reasons")) {
        for (const auto& reason : metrics["failure_reasons"]) std::cerr << "shoal:   " << reason.get<std::string>() << std::endl;
      }
    }
  } else {
    success = completed;
  }
  folder.manifest()["total_wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - launched).count();
  folder.mark_finished(success);
  // stdout, one line for scripts: "report: <report.md>" (the report tool's), or without a report
  // "run: <run folder>".
  if (!options.report) std::cout << "run: " << run_dir.string() << std::endl;
  if (options.report && report_code != 0) std::cerr << "shoal: the report failed (exit " << report_code << ")" << std::endl;
  return completed ? 0 : 1;
}

}  // namespace

Subcommand add_run_command(CLI::App& app, std::vector<ExitObserverFactory> observers) {
  auto options = std::make_shared<RunCommandOptions>();
  CLI::App* command = app.add_subcommand(
      "run", "run a scenario to its end: processes (or the in-process engine), records, metrics, report");
  command->add_option("scenario", options->scenario, "scenario YAML file")->required()->check(CLI::ExistingFile);
  command->add_option("--mode", options->mode, "lockstep | realtime | inprocess (default: the scenario's run.mode)")
      ->check(CLI::IsMember({"lockstep", "realtime", "inprocess"}));
  command->add_option("--seed", options->seed, "the scenario seed (every random stream derives from it)")
      ->check(seed_check());
  command->add_option("--set", options->sets, "override a scenario value by its dotted key (repeat)");
  command->add_option("--runs-dir", options->runs_dir, "where run folders are created")->capture_default_str();
  command->add_flag("!--no-report", options->report, "skip metrics and report");
  command->add_flag("!--no-plots", options->plots, "metrics and report without the plots");
  command->add_flag("--secure", options->secure,
                    "DDS Security: a CA and one identity per process, each with only its own topics "
                    "(docs/security.md; lockstep and realtime)");
  command->add_option("--hosts", options->hosts,
                      "place the processes on hosts (a file with hosts, launcher_host and place: instance: host; "
                      "docs/deploy.md)")
      ->check(CLI::ExistingFile);
  command->add_option("--domain", options->domain,
                      "the run's DDS domain id (1-232; default: the lowest free one), taken before anything "
                      "starts, so an observer can join before tick 0 (docs/topics.md)")
      ->check(CLI::Range(1, 232));
  return {command, [options, observers = std::move(observers), command] {
            options->argv = {"shoal", "run"};
            for (const auto& arg : command->remaining()) options->argv.push_back(arg);
            options->argv.push_back(options->scenario.string());
            for (const auto& s : options->sets) options->argv.insert(options->argv.end(), {"--set", s});
            if (!options->mode.empty()) options->argv.insert(options->argv.end(), {"--mode", options->mode});
            if (options->seed) options->argv.insert(options->argv.end(), {"--seed", std::to_string(*options->seed)});
            if (options->secure) options->argv.push_back("--secure");
            if (!options->hosts.empty()) options->argv.insert(options->argv.end(), {"--hosts", options->hosts.string()});
            if (options->domain) options->argv.insert(options->argv.end(), {"--domain", std::to_string(*options->domain)});
            return run_mission(*options, observers);
          }};
}

Subcommand add_report_command(CLI::App& app) {
  auto run_dir = std::make_shared<std::filesystem::path>();
  CLI::App* command = app.add_subcommand("report", "rebuild metrics.json, report.md and the plots of a run folder");
  command->add_option("run_dir", *run_dir, "run folder")->required()->check(CLI::ExistingDirectory);
  return {command, [run_dir] { return run_report_tool(default_source_dir(), *run_dir); }};
}

Subcommand add_demo_command(CLI::App& app, std::vector<ExitObserverFactory> observers) {
  auto options = std::make_shared<RunCommandOptions>();
  CLI::App* command = app.add_subcommand("demo", "run the paper scenario (deploy/scenarios/paper.yaml) with its report");
  command->add_option("--mode", options->mode, "lockstep | realtime | inprocess")
      ->check(CLI::IsMember({"lockstep", "realtime", "inprocess"}));
  command->add_option("--runs-dir", options->runs_dir, "where run folders are created")->capture_default_str();
  return {command, [options, observers = std::move(observers)] {
            options->scenario = default_source_dir() / "deploy" / "scenarios" / "paper.yaml";
            options->argv = {"shoal", "demo"};
            return run_mission(*options, observers);
          }};
}

}  // namespace shoal::deploy
