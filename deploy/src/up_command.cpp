// `shoal up`: expand the manifest, then supervise its instances in the foreground or, with
// --detach, in a background process that the command waits for until every instance started.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>

#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/common/dds.hpp"
#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/python_script.hpp"
#include "shoal/common/run_folder.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/launcher_state.hpp"

namespace shoal::deploy {
namespace {

// Refuses a run dir whose supervisor is still alive: two runs would share logs and state.
void require_no_live_run(const std::filesystem::path& run_dir) {
  const auto file = launcher_state_path(run_dir);
  if (!std::filesystem::exists(file)) return;
  LauncherState state;
  try {
    state = read_launcher_state(file);
  } catch (const std::exception&) {
    return;  // unreadable leftovers of an old run are overwritten
  }
  if (supervisor_alive(state)) {
    throw std::runtime_error("a run is already up in " + run_dir.string() + " (supervisor pid " +
                             std::to_string(state.supervisor_pid) + "); `shoal down --run-dir " +
                             run_dir.string() + "` first");
  }
}

int supervise(const UpOptions& options, const ExpandedManifest& expanded,
              const std::vector<ExitObserverFactory>& factories,
              const std::function<void()>& on_all_started) {
  const auto& context = expanded.context;
  const UpSession session{context.domain_id, context.run_dir, &expanded.instances};
  std::vector<std::unique_ptr<ExitObserver>> observers;
  for (const auto& factory : factories) {
    if (auto observer = factory(session)) observers.push_back(std::move(observer));
  }

  SupervisorOptions supervisor_options;
  supervisor_options.run_dir = context.run_dir;
  supervisor_options.grace_period_s = options.grace_period_s;
  supervisor_options.adopt_orphans = true;  // shoal's own process: every child is the run's
  supervisor_options.manifest = std::filesystem::absolute(options.manifest.manifest);
  supervisor_options.domain_id = context.domain_id;
  Supervisor supervisor(expanded.instances, supervisor_options);
  for (auto& observer : observers) supervisor.add_observer(*observer);
  return supervisor.run(on_all_started);
}

// Forks the supervisor into its own session, its output in <run-dir>/supervisor.log, and
// waits until it says every instance has started (or dies).
int detach_and_supervise(const UpOptions& options, const ExpandedManifest& expanded,
                         const std::vector<ExitObserverFactory>& factories) {
  const auto& run_dir = expanded.context.run_dir;
  const auto log = run_dir / "supervisor.log";
  int ready[2];
  if (::pipe2(ready, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("pipe2 failed: ") + std::strerror(errno));
  }
  std::cout.flush();
  std::cerr.flush();
  const pid_t child = ::fork();
  if (child < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));

  if (child == 0) {
    ::close(ready[0]);
    ::setsid();
    const int null_fd = ::open("/dev/null", O_RDONLY);
    const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    if (log_fd >= 0) {
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
    }
    if (null_fd > STDERR_FILENO) ::close(null_fd);
    if (log_fd > STDERR_FILENO) ::close(log_fd);
    int ready_fd = ready[1];
    return supervise(options, expanded, factories, [&ready_fd] {
      const char ok[] = "ok";
      [[maybe_unused]] const auto written = ::write(ready_fd, ok, 2);
      ::close(ready_fd);
      ready_fd = -1;
    });
  }

  ::close(ready[1]);
  char answer[2] = {};
  ssize_t got = 0;
  for (ssize_t n; got < 2 && (n = ::read(ready[0], answer + got, 2 - got)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    got += n;
  }
  ::close(ready[0]);
  if (got == 2 && answer[0] == 'o' && answer[1] == 'k') {
    std::cerr << "shoal: up in the background, supervisor pid " << child << "; shoal ps|logs|down"
              << " --run-dir " << run_dir.string() << std::endl;
    return 0;
  }
  std::cerr << "shoal: the supervisor did not start every instance; see " << log.string()
            << std::endl;
  return 1;
}

}  // namespace

// Every instance, and this process (the launcher's Ready and ProcessExit), joins the domain with
// its own identity (docs/security.md); an instance without one is refused before anything starts.
static void secure_instances(const std::filesystem::path& security_dir, std::vector<Instance>& instances) {
  for (Instance& instance : instances) {
    const std::filesystem::path identity = security_dir / instance.name;
    if (!std::filesystem::is_directory(identity)) {
      throw UsageError("--secure: no DDS identity for instance " + instance.name + " in " + security_dir.string());
    }
    instance.env.emplace_back(dds::kIdentityVariable, identity.string());
  }
  const std::filesystem::path launcher = security_dir / "launcher";
  if (!std::filesystem::is_directory(launcher)) {
    throw UsageError("--secure: no DDS identity for the launcher in " + security_dir.string());
  }
  ::setenv(dds::kIdentityVariable, launcher.c_str(), 1);
}

// With hosts, each host's Cyclone config in the run dir (manifest.hpp), and the launcher's own
// participant (its Ready and ProcessExit) on its host's.
static void write_host_configs(const ExpandedManifest& expanded) {
  const Manifest& manifest = expanded.manifest;
  if (manifest.hosts.empty()) return;
  write_host_dds_configs(manifest.hosts, expanded.context.run_dir);
  // launcher.xml: what `shoal fault` on the launcher's host joins with.
  const std::filesystem::path launcher = host_dds_config_path(expanded.context.run_dir, "launcher");
  write_file_atomically(launcher, host_dds_config(manifest.hosts, *find_host(manifest.hosts, manifest.launcher_host)));
  const std::string uri = "file://" + launcher.string();
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
}

// --secure on a manifest: its instances must be a mission's (the identities are per role).
static int mission_vehicles(const std::vector<Instance>& instances) {
  int vehicles = 0;
  for (const Instance& instance : instances) {
    if (instance.name == "comms" || instance.name == "rosv" || instance.name == "physics") continue;
    const std::optional<int> index = vehicle_index(instance.name);
    if (!index) {
      throw UsageError("--secure: instance " + instance.name + " is not one of a mission's (comms, rosv, v<i>, "
                       "physics), which have the identities docs/security.md lists");
    }
    vehicles = std::max(vehicles, *index + 1);
  }
  return vehicles;
}

std::filesystem::path make_identities(const std::filesystem::path& run_dir, std::uint32_t domain_id, int vehicles) {
  const std::filesystem::path script = default_source_dir() / "deploy" / "security" / "shoal_security.py";
  const int code = run_python_script(script, {run_dir.string(), "--domain", std::to_string(domain_id), "--vehicles",
                                              std::to_string(vehicles)});
  if (code != 0) {
    throw std::runtime_error("--secure: the DDS Security set-up (" + script.string() + ") failed with exit code " +
                             std::to_string(code));
  }
  return run_dir / "security";
}

// A mission's manifest (its physics instance reads `--scenario FILE [--set K=V]...`) makes its
// run dir a run folder like `shoal run`'s: the resolved scenario as <run-dir>/scenario.yaml,
// so `shoal report` and `shoal fault` (which checks nodes against it) need nothing more. A run
// dir that has one already (`shoal run`'s own) keeps it.
static void write_mission_scenario(const std::vector<Instance>& instances, const std::filesystem::path& run_dir) {
  const std::filesystem::path target = run_dir / "scenario.yaml";
  if (std::filesystem::exists(target)) return;
  for (const Instance& instance : instances) {
    if (instance.name != "physics") continue;
    std::filesystem::path scenario;
    std::vector<std::string> sets;
    for (std::size_t i = 0; i + 1 < instance.args.size(); ++i) {
      if (instance.args[i] == "--scenario") scenario = instance.args[i + 1];
      if (instance.args[i] == "--set") sets.push_back(instance.args[i + 1]);
    }
    if (scenario.empty()) return;
    write_file_atomically(target, dump_scenario(load_scenario(scenario, sets)));  // ConfigError → exit 2
    return;
  }
}

int run_up(const UpOptions& options, const std::vector<ExitObserverFactory>& observers) {
  // A parse first, so a bad manifest is refused before a domain is taken or anything starts.
  refuse_inprocess_mission_manifest(options.manifest.manifest);
  load_manifest(options.manifest.manifest);
  require_no_live_run(std::filesystem::absolute(options.manifest.run_dir).lexically_normal());

  // The run's domain: the user's, or the lowest free one, held until the supervisor ends.
  std::optional<DomainLease> lease;
  int domain_id = 0;
  if (options.manifest.domain_id) {
    domain_id = *options.manifest.domain_id;
  } else {
    lease.emplace(allocate_domain());
    domain_id = static_cast<int>(lease->id());
  }

  auto expanded = load_and_expand(options.manifest, domain_id, /*require_binaries=*/true);
  std::filesystem::path security_dir = options.security_dir;
  if (options.secure && security_dir.empty()) {
    const int vehicles = mission_vehicles(expanded.instances);  // refuses before anything is made
    std::filesystem::create_directories(expanded.context.run_dir);
    security_dir = make_identities(expanded.context.run_dir, static_cast<std::uint32_t>(domain_id), vehicles);
  }
  if (!security_dir.empty()) secure_instances(security_dir, expanded.instances);
  std::filesystem::create_directories(expanded.context.run_dir / "logs");
  write_mission_scenario(expanded.instances, expanded.context.run_dir);
  write_host_configs(expanded);
  std::cerr << "shoal: up: " << expanded.instances.size() << " instance(s) from "
            << options.manifest.manifest.string() << ", domain " << domain_id << ", run dir "
            << expanded.context.run_dir.string() << std::endl;
  if (options.detach) return detach_and_supervise(options, expanded, observers);
  return supervise(options, expanded, observers, {});
}

Subcommand add_up_command(CLI::App& app, std::vector<ExitObserverFactory> observers) {
  auto options = std::make_shared<UpOptions>();
  CLI::App* command = app.add_subcommand(
      "up", "start the manifest's processes and supervise them until they end or Ctrl-C");
  add_manifest_options(*command, options->manifest, "the lowest free id, held while the run lasts");
  command->add_flag("-d,--detach", options->detach,
                    "supervise in the background; return once every instance has started");
  command->add_flag("--secure", options->secure,
                    "DDS Security for a mission's manifest: a CA and one identity per process in "
                    "<run-dir>/security (docs/security.md)");
  command->add_option("--grace-period", options->grace_period_s,
                      "seconds from SIGTERM to SIGKILL when tearing down")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  return {command, [options, observers = std::move(observers)] { return run_up(*options, observers); }};
}

}  // namespace shoal::deploy
