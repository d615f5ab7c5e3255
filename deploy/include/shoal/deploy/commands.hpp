#pragma once
// The launcher's subcommands. Each add_*_command() registers one subcommand and its options
// on the CLI11 app and returns what runs it; main() collects them and hands over to run_cli().
// A new subcommand is one more add_*_command() and one more line in main().
//
//   shoal up -f MANIFEST [--run-dir DIR] [--domain N] [--seed N] [--var K=V]... [-d]
//            [--grace-period S] [--bin-dir DIR]
//   shoal down [--run-dir DIR] [--timeout S]
//   shoal ps [--run-dir DIR]
//   shoal logs [--run-dir DIR] [-f] [INSTANCE|SERVICE...]
//   shoal compose -f MANIFEST [-o FILE] [--image IMAGE] [--run-dir DIR] [--domain N] ...
//   shoal validate SCENARIO [--set KEY=VALUE]... [-q]
//   shoal fault RUN_DIR KIND [KIND's options] [--for S] [--vehicles N] [--scenario FILE]
//               [--domain N] [--timeout S]        KIND: cut silence loss latency partition clear
//   shoal run SCENARIO [--mode lockstep|realtime|inprocess] [--seed N] [--set KEY=VALUE]...
//             [--runs-dir DIR] [--no-report] [--no-plots]
//   shoal report RUN_DIR
//   shoal topics [RUN_DIR] [--domain N] [--wait-s S] [--settle-s S] [--json]
//   shoal demo [--mode M] [--runs-dir DIR]
//   shoal tune SCENARIO [--id ID] [--mode inprocess|lockstep] [--seed N] [--duration S]
//              [--design-size N] [--test-runs N] [--verification-candidates N]
//              [--verification-seeds N] [--direct-budget N] [--jobs N] ...  (issue 12)
//   shoal sweep SCENARIO --grid KEY=V1,V2,... [--grid ...] [--seeds N] [--seed FIRST] [--id ID]
//               [--mode inprocess|lockstep] [--set KEY=VALUE]... [--duration S] [--jobs N]  (issue 14)
//   shoal experiment CAMPAIGN.yaml [--id ID] [--experiments-dir DIR] [--jobs N] [--engine local|slurm]
//                    [--keep-records]  (issue 14)
//   shoal export RUN_DIR --mcap [--out FILE] [--pose-rate-hz HZ]  (issue 17, docs/interop.md)
//
// The run dir defaults to .shoal/ in the current directory.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/deploy/instances.hpp"
#include "shoal/deploy/supervisor.hpp"

namespace shoal::deploy {

// A bad command line found after parsing (e.g. a malformed --var): exit code 2, like a
// CLI11 parse error or a bad manifest.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One registered subcommand: its CLI11 app, and what runs it (returning the exit code) once
// the command line has been parsed.
struct Subcommand {
  CLI::App* cli = nullptr;
  std::function<int()> run;
};

// Parses argv and runs the chosen subcommand. Exit codes: the subcommand's; 2 for an unknown
// option, a bad value, a bad manifest or a UsageError; 1 for any other error.
int run_cli(CLI::App& app, const std::vector<Subcommand>& subcommands, int argc, char** argv);

// The check of every --seed option: a decimal integer from 0 to 2^64 - 1, else a CLI11
// ValidationError naming the value (CLI11's own conversion wraps -1 to 2^64 - 1 and saturates
// a 23-digit number).
CLI::Validator seed_check();

// Makes the folder an option names (--runs-dir, --sweeps-dir, ...) when it is missing; a file
// there, or a folder that cannot be made, is a UsageError naming the option and the path.
void require_folder(const std::string& option, const std::filesystem::path& folder);

// --- options shared by the commands that expand a manifest (up, compose) ----------------------

struct ManifestOptions {
  std::filesystem::path manifest;              // -f
  std::filesystem::path run_dir = ".shoal";    // ${RUN_DIR}, made absolute
  std::optional<int> domain_id;                // ${DOMAIN_ID}; see each command for the default
  std::uint64_t seed = 0;                      // ${SEED}
  std::vector<std::string> vars;               // KEY=VALUE
  std::filesystem::path bin_dir;               // empty: the manifest's bin_dir, else shoal's dir
  std::filesystem::path source_dir;            // empty: default_source_dir()
};

// Adds -f, --run-dir, --domain, --seed, --var, --bin-dir, --source-dir; `domain_default` says
// in --help what happens without --domain.
void add_manifest_options(CLI::App& command, ManifestOptions& options,
                          const std::string& domain_default);

// The context for expand_instances(); throws UsageError for a malformed or reserved --var.
ExpansionContext make_expansion_context(const ManifestOptions& options, int domain_id);

struct ExpandedManifest {
  Manifest manifest;
  ExpansionContext context;
  std::vector<Instance> instances;
};

// Loads the manifest (--bin-dir beating its bin_dir) and expands it: the one path from a
// command line to instances, for up and compose alike. Throws ConfigError or UsageError.
// A manifest path that does not exist inside an inprocess run's folder: refused with what to do
// instead (an inprocess run is one process and writes no mission.yaml). @throws UsageError.
void refuse_inprocess_mission_manifest(const std::filesystem::path& manifest);

ExpandedManifest load_and_expand(const ManifestOptions& options, int domain_id,
                                 bool require_binaries);

// --- up -------------------------------------------------------------------------------------

struct UpOptions {
  ManifestOptions manifest;  // without --domain a free domain id is allocated (and held)
  bool detach = false;         // -d: supervise in the background, return once all started
  double grace_period_s = 5;   // [s] SIGTERM → SIGKILL at teardown
  // DDS Security (docs/security.md): the run's identities (deploy/security/shoal_security.py);
  // each instance joins as <security_dir>/<instance name>, the launcher as .../launcher. Empty:
  // no security.
  std::filesystem::path security_dir;
  // --secure: make them (in <run-dir>/security, for a mission's instances: comms, rosv, v<i>,
  // physics) when security_dir is empty.
  bool secure = false;
};

// The run's DDS Security identities, CA and signed documents, in <run>/security (owner-only),
// made by deploy/security/shoal_security.py with openssl (docs/security.md). Returns the folder.
std::filesystem::path make_identities(const std::filesystem::path& run_dir, std::uint32_t domain_id, int vehicles);

// What an observer factory gets to know about the run.
struct UpSession {
  int domain_id = 0;
  std::filesystem::path run_dir;
  const std::vector<Instance>* instances = nullptr;
};

// Makes an exit observer for a run (e.g. a DDS publisher of ProcessExit). Called in the
// supervising process, after the fork of --detach, so DDS entities are created there.
using ExitObserverFactory = std::function<std::unique_ptr<ExitObserver>(const UpSession&)>;

int run_up(const UpOptions& options, const std::vector<ExitObserverFactory>& observers = {});
Subcommand add_up_command(CLI::App& app, std::vector<ExitObserverFactory> observers = {});

// --- down -----------------------------------------------------------------------------------

struct DownOptions {
  std::filesystem::path run_dir = ".shoal";
  // [s] how long to wait for the supervisor beyond its grace period before killing it and the
  // recorded process groups directly.
  double timeout_s = 10;
};

int run_down(const DownOptions& options);
Subcommand add_down_command(CLI::App& app);

// --- ps -------------------------------------------------------------------------------------

struct PsOptions {
  std::filesystem::path run_dir = ".shoal";
};

// The table: INSTANCE PID STATE RESTARTS UPTIME, after one line about the supervisor.
int run_ps(const PsOptions& options, std::ostream& out);
Subcommand add_ps_command(CLI::App& app);

// --- logs -----------------------------------------------------------------------------------

struct LogsOptions {
  std::filesystem::path run_dir = ".shoal";
  std::vector<std::string> names;  // instances or services; empty = all
  bool follow = false;             // -f: keep printing until the supervisor has ended
};

int run_logs(const LogsOptions& options, std::ostream& out);
Subcommand add_logs_command(CLI::App& app);

// --- compose --------------------------------------------------------------------------------

struct ComposeCommandOptions {
  ManifestOptions manifest;  // without --domain, DOMAIN_ID is 1
  std::filesystem::path output = "docker-compose.yml";  // "-" for stdout
  std::string image = "shoal:bookworm";  // what deploy/Dockerfile builds
};

int run_compose(const ComposeCommandOptions& options);
Subcommand add_compose_command(CLI::App& app);

// --- validate -------------------------------------------------------------------------------

// `shoal validate SCENARIO [--set k=v]... [-q]`: exit 0 and the resolved scenario, or exit 2
// naming file, line and key.
Subcommand add_validate_command(CLI::App& app);

// --- fault ----------------------------------------------------------------------------------

// `shoal fault RUN_DIR KIND ...` (issue 5, "Faults"): one FaultCommand to the running swarm's
// channel (shoal-comms), then the FaultEvent that answers it.
//
//   cut       --from A --to B [--both]         cut the link A -> B (--both: and B -> A)
//   silence   --node A                         A neither sends nor hears
//   loss      --value P [--from A --to B [--both]]   loss probability P in [0, 1]
//   latency   --value S [--from A --to B [--both]]   extra one-way latency S >= 0 [s]
//             (loss and latency without --from/--to act on every link)
//   partition --group A,B --group C,D [...]    >= 2 disjoint groups; nodes named in no group
//                                              form one more group together
//   clear     --id N                           ends fault N (a scenario's or a command's channel fault)
//   sensor    --node A --sensor S --mode M     a sensor of A off, stuck or garbage (physics applies
//             it, and answers; issue 14): S imu, dvl, depth, joints, obstacle on a vehicle, gps,
//             heading, usbl on the ROSV; M off, stuck, garbage. Give --for: clear does not reach it.
//   --for S   [s] > 0: the fault ends S simulated seconds after it takes effect; without it
//             the fault lasts until cleared. Every fault starts at the channel's next tick.
//
// The domain id is launcher.json's (written by `shoal up`), else manifest.json's domain_id,
// unless --domain is given. Node names (rosv, v0, v1, ...) are checked against the run's
// scenario (--scenario, else RUN_DIR/scenario.yaml or RUN_DIR/resolved_scenario.yaml), else
// against --vehicles N. Fault ids: the scenario's faults take 1..n, so a command takes the
// next id above max(n, 1000), counted in RUN_DIR/fault_ids (the last id issued, as text,
// under an flock), so ids never depend on the wall clock and never repeat within a run dir.
//
// Exit codes: 0 when the channel reports the fault in effect (or cleared); 2 for a bad command
// line (unknown node, value out of range, ...; the message names the option); 1 when no swarm
// answers on the domain within --timeout, no FaultEvent comes within --timeout, or the channel
// refuses the command.
struct FaultOptions {
  std::filesystem::path run_dir;
  std::string kind;                          // the chosen KIND
  std::string from, to;                      // --from, --to: node names
  bool both_ways = false;                    // --both
  std::string node;                          // --node
  std::string sensor, mode;                  // sensor --sensor, --mode
  std::optional<double> value;               // --value: loss [1] or latency [s]
  std::vector<std::string> groups;           // --group A,B,...
  std::optional<double> duration_s;          // --for [s]; unset = until cleared
  std::optional<std::uint64_t> clear_id;     // clear --id
  std::optional<int> vehicles;               // --vehicles: swarm size without a scenario
  std::filesystem::path scenario;            // --scenario; empty = look in RUN_DIR
  std::optional<int> domain_id;              // --domain; unset = from the run dir
  double timeout_s = 5;                      // [s] bound on each wait (match, then event)
};

int run_fault(const FaultOptions& options, std::ostream& out);
Subcommand add_fault_command(CLI::App& app);

// --- run, report, demo (issue 6) ------------------------------------------------------------

// `shoal run SCENARIO`: a run folder under --runs-dir (default runs/), the resolved scenario,
// the mission's processes through a generated manifest (mission.yaml; lockstep and realtime)
// or the in-process engine, progress on stderr, then metrics.json, report.md and the plots
// (deploy/report/shoal_report.py). Prints "report: <path>". Exit 0 when the run reached its last
// tick (whatever its success), 1 when it did not, 2 for a bad scenario or command line.
Subcommand add_run_command(CLI::App& app, std::vector<ExitObserverFactory> observers = {});
// `shoal report RUN_DIR`: metrics, report and plots again from the records.
Subcommand add_report_command(CLI::App& app);

// The DDS domain of a running swarm's run dir: launcher.json's (`shoal up`), else manifest.json's
// domain_id (`shoal run` in lockstep or realtime). @throws UsageError when neither has one.
int domain_of_run_dir(const std::filesystem::path& run_dir);
// A run dir whose run has ended (launcher.json's phase finished or its launcher gone, or
// manifest.json finished): its domain may by now be another run's, so the tools that join a
// running swarm (`shoal fault`, `shoal topics`) refuse it. @throws UsageError saying so.
void refuse_finished_run(const std::filesystem::path& run_dir);

// Sets this process up to join a running swarm's DDS domain as the run's own tools do: as the
// run's `identity` when the run is secured (RUN_DIR/security/<identity>, docs/security.md), and
// through the launcher's Cyclone config when the run is placed on hosts (RUN_DIR/dds/launcher.xml,
// docs/deploy.md). Call before the participant is made. Returns whether the run is secured.
bool join_run_dds(const std::filesystem::path& run_dir, const std::string& identity);

// `shoal topics [RUN_DIR] [--domain N] [--wait-s S] [--settle-s S] [--json]`: the topics, QoS
// and processes of a running swarm, as discovery shows them (docs/topics.md).
Subcommand add_topics_command(CLI::App& app);
Subcommand add_export_command(CLI::App& app);
// `shoal demo`: `shoal run <source>/deploy/scenarios/paper.yaml`.
Subcommand add_demo_command(CLI::App& app, std::vector<ExitObserverFactory> observers = {});

// --- tune (issue 12) ------------------------------------------------------------------------

// `shoal tune SCENARIO`: the ANN tuner's whole pipeline into tuning/<id>/ (summary.json,
// dataset.csv, model.json, report.md, plots); each simulation is `shoal run` of this binary.
// Exit 0 when the report is written, 2 for a bad scenario, command line or tuning folder.
Subcommand add_tune_command(CLI::App& app);

// --- sweep (issue 14) -----------------------------------------------------------------------

// `shoal sweep SCENARIO --grid KEY=V1,V2,... [--grid ...] --seeds N`: one run per grid point and
// seed into sweeps/<id>/ (results.csv, summary.csv, plots), resumable. Exit 0 when the summary is
// written, 2 for a bad grid key or value (before any run starts) or a folder of another sweep.
Subcommand add_sweep_command(CLI::App& app);

// `shoal experiment CAMPAIGN.yaml`: every case of a fault campaign over its seeds into
// experiments/<id>/ (ann_tuner/include/shoal/ann_tuner/experiment.hpp), resumable. Exit 0 when
// every scheduled fault took effect in every run, 1 when one did not (the table says which), 2
// for a bad campaign or case (before any run starts) or a folder of another campaign.
Subcommand add_experiment_command(CLI::App& app);

}  // namespace shoal::deploy
