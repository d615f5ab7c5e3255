// `shoal fault RUN_DIR KIND ...`: checks a fault against the run's swarm, sends it to the
// running channel as one FaultCommand and reports the FaultEvent that answers it (the options,
// the id rule and the exit codes are in commands.hpp). Everything the user typed is checked
// before any DDS entity exists, so a bad command line never reaches the swarm.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>
#include <thread>

#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/common/dds.hpp"
#include "shoal/common/domain_allocator.hpp"
#include "shoal/common/run_folder.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/launcher_state.hpp"
#include "shoal/deploy/process_table.hpp"

namespace shoal::deploy {
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kOrigin = "shoal fault";
// Command fault ids start above this (and above the scenario's own 1..n).
constexpr std::uint64_t kCommandFaultIdBase = 1000;

// --- the swarm the command is for -----------------------------------------------------------

struct Swarm {
  int vehicle_count = 0;
  std::size_t scenario_fault_count = 0;  // ids 1..n are the scenario's
};

// The run's scenario file: --scenario, else one stored in the run dir; empty when none.
std::filesystem::path scenario_file(const FaultOptions& options) {
  if (!options.scenario.empty()) return options.scenario;
  for (const char* name : {"scenario.yaml", "resolved_scenario.yaml"}) {
    const auto candidate = options.run_dir / name;
    if (std::filesystem::is_regular_file(candidate)) return candidate;
  }
  return {};
}

Swarm swarm_of(const FaultOptions& options) {
  if (options.vehicles && (*options.vehicles < 1 ||
                           *options.vehicles + 1 > static_cast<int>(shoal_msg_MAX_NODES))) {
    throw UsageError("--vehicles " + std::to_string(*options.vehicles) + ": must be in [1, " +
                     std::to_string(shoal_msg_MAX_NODES - 1) + "]");
  }
  const auto file = scenario_file(options);
  if (file.empty()) {
    if (!options.vehicles) {
      throw UsageError("--vehicles: " + options.run_dir.string() +
                       " holds no scenario (scenario.yaml); give --scenario FILE or --vehicles N");
    }
    return {.vehicle_count = *options.vehicles, .scenario_fault_count = 0};
  }
  const Scenario scenario = load_scenario(file);  // ConfigError names file, line and key
  if (options.vehicles && *options.vehicles != scenario.vehicles.count) {
    throw UsageError("--vehicles " + std::to_string(*options.vehicles) + ": the run's scenario " +
                     file.string() + " has " + std::to_string(scenario.vehicles.count) + " vehicles");
  }
  return {.vehicle_count = scenario.vehicles.count, .scenario_fault_count = scenario.faults.size()};
}

// The domain id: --domain, else the run dir's.
int domain_of(const FaultOptions& options) {
  return options.domain_id ? *options.domain_id : domain_of_run_dir(options.run_dir);
}

// --- the command line as a FaultCommand -----------------------------------------------------

std::string format(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

std::string known_nodes(int vehicle_count) {
  const auto names = node_names(vehicle_count);
  return names.size() <= 2 ? "rosv, v0" : "rosv, v0.." + names.back();
}

comms::NodeId node_of(const std::string& option, const std::string& name, int vehicle_count) {
  if (name.empty()) throw UsageError(option + ": a node name is required");
  const auto id = comms::node_id(name, vehicle_count);
  if (!id) {
    throw UsageError(option + " " + name + ": not a node of this swarm (" +
                     known_nodes(vehicle_count) + ")");
  }
  return *id;
}

// Fills src/dst of a link fault; `optional` allows neither (= every link, src = BROADCAST).
void set_link(const FaultOptions& options, int vehicle_count, bool optional,
              shoal_msg_FaultCommand& command) {
  if (options.from.empty() && options.to.empty() && optional) {
    command.src = shoal_msg_BROADCAST;
    command.dst = shoal_msg_BROADCAST;
    if (options.both_ways) throw UsageError("--both: needs --from and --to");
    return;
  }
  if (options.from.empty() || options.to.empty()) {
    throw UsageError(std::string(options.from.empty() ? "--from" : "--to") +
                     ": --from and --to go together" + (optional ? " (neither = every link)" : ""));
  }
  command.src = node_of("--from", options.from, vehicle_count);
  command.dst = node_of("--to", options.to, vehicle_count);
  if (command.src == command.dst) throw UsageError("--to " + options.to + ": the same node as --from");
  command.both_ways = options.both_ways;
}

std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> names;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');) names.push_back(name);
  if (!list.empty() && list.back() == ',') names.emplace_back();
  return names;
}

// groups[i] = group of node i; nodes named in no group share one more group.
void set_partition(const FaultOptions& options, int vehicle_count, shoal_msg_FaultCommand& command,
                   std::vector<std::uint16_t>& group_of) {
  if (options.groups.size() < 2) throw UsageError("--group: a partition needs at least 2 groups");
  const auto node_count = static_cast<std::size_t>(vehicle_count) + 1;
  group_of.assign(node_count, static_cast<std::uint16_t>(options.groups.size()));
  std::vector<bool> named(node_count, false);
  for (std::size_t g = 0; g < options.groups.size(); ++g) {
    const auto names = split_names(options.groups[g]);
    if (names.empty()) throw UsageError("--group '" + options.groups[g] + "': the group is empty");
    for (const auto& name : names) {
      const comms::NodeId id = node_of("--group", name, vehicle_count);
      if (named[id]) throw UsageError("--group " + name + ": the node is in two groups");
      named[id] = true;
      group_of[id] = static_cast<std::uint16_t>(g);
    }
  }
  dds::point_sequence(command.groups, std::span<std::uint16_t>(group_of));
}

double checked_value(const FaultOptions& options, bool is_loss) {
  if (!options.value) throw UsageError("--value: required");
  const double v = *options.value;
  if (is_loss && !(v >= 0.0 && v <= 1.0)) {
    throw UsageError("--value " + format(v) + ": a loss probability must be in [0, 1]");
  }
  if (!is_loss && !(v >= 0.0 && std::isfinite(v))) {
    throw UsageError("--value " + format(v) + ": a latency must be >= 0 s");
  }
  return v;
}

// The sample for the command line, all but fault_id; `group_of` holds the partition's groups.
shoal_msg_FaultCommand command_of(const FaultOptions& options, const Swarm& swarm,
                                  std::vector<std::uint16_t>& group_of) {
  shoal_msg_FaultCommand command{};
  command.start_t = -1.0;  // at the channel's next tick
  command.duration_s = -1.0;
  if (options.duration_s) {
    if (!(*options.duration_s > 0.0 && std::isfinite(*options.duration_s))) {
      throw UsageError("--for " + format(*options.duration_s) + ": must be > 0 s");
    }
    command.duration_s = *options.duration_s;
  }
  dds::set_string(command.origin, kOrigin);
  // Only the swarm of this folder acts on it (lockstep_dds/admission.hpp, RunGuard).
  const std::string run_text = run_folder_identity(options.run_dir);
  // A path beyond the field's 256 bytes could only be cut: then any run on the domain may take it.
  if (run_text.size() < sizeof command.run) dds::set_string(command.run, run_text);
  const int n = swarm.vehicle_count;
  if (options.kind == "cut") {
    command.kind = shoal_msg_FAULT_CUT_LINK;
    set_link(options, n, /*optional=*/false, command);
  } else if (options.kind == "silence") {
    command.kind = shoal_msg_FAULT_SILENCE_NODE;
    command.src = node_of("--node", options.node, n);
    command.dst = shoal_msg_BROADCAST;
  } else if (options.kind == "loss" || options.kind == "latency") {
    const bool is_loss = options.kind == "loss";
    command.kind = is_loss ? shoal_msg_FAULT_OVERRIDE_LOSS : shoal_msg_FAULT_OVERRIDE_LATENCY;
    command.value = checked_value(options, is_loss);
    set_link(options, n, /*optional=*/true, command);
  } else if (options.kind == "partition") {
    command.kind = shoal_msg_FAULT_PARTITION;
    set_partition(options, n, command, group_of);
  } else if (options.kind == "sensor") {
    command.kind = shoal_msg_FAULT_SENSOR;
    command.src = node_of("--node", options.node, n);
    command.dst = shoal_msg_BROADCAST;
    const std::optional<SensorName> sensor = sensor_name(options.sensor);
    if (!sensor) {
      throw UsageError("--sensor " + options.sensor + ": one of imu, dvl, depth, joints, obstacle (a vehicle's), "
                       "gps, heading, usbl (the ROSV's)");
    }
    if (!sensor_fault_mode(options.mode)) throw UsageError("--mode " + options.mode + ": one of off, stuck, garbage");
    if (is_rosv_sensor(*sensor) != (options.node == kRosvNode)) {
      throw UsageError("--sensor " + options.sensor + ": not a sensor of " + options.node + " (" +
                       (options.node == kRosvNode ? "gps, heading, usbl" : "imu, dvl, depth, joints, obstacle") + ")");
    }
    dds::set_string(command.sensor, options.sensor);
    dds::set_string(command.mode, options.mode);
  } else if (options.kind == "clear") {
    command.kind = shoal_msg_FAULT_CLEAR;
    if (!options.clear_id || *options.clear_id < 1 || *options.clear_id > UINT32_MAX) {
      throw UsageError("--id: a fault id in [1, " + std::to_string(UINT32_MAX) + "] is required");
    }
    command.fault_id = static_cast<std::uint32_t>(*options.clear_id);
  } else {
    throw UsageError("unknown fault kind '" + options.kind + "'");
  }
  return command;
}

// The next command fault id of the run dir (see commands.hpp), under an flock so concurrent
// `shoal fault` calls never share one.
std::uint32_t next_fault_id(const std::filesystem::path& run_dir, std::size_t scenario_fault_count) {
  const auto path = run_dir / "fault_ids";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + path.string() + ": " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }  // also releases the flock
  } closer{fd};
  if (::flock(fd, LOCK_EX) != 0) throw std::runtime_error("cannot lock " + path.string());
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof(text) - 1, 0);
  std::uint64_t last = 0;
  if (n > 0) {
    try {
      last = std::stoull(std::string(text, static_cast<std::size_t>(n)));
    } catch (const std::exception&) {
      throw std::runtime_error(path.string() + ": not a fault id");
    }
  }
  const std::uint64_t id =
      std::max<std::uint64_t>(last, std::max<std::uint64_t>(kCommandFaultIdBase, scenario_fault_count)) + 1;
  if (id > UINT32_MAX) throw std::runtime_error(path.string() + ": fault ids exhausted");
  const std::string out = std::to_string(id) + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, out.data(), out.size(), 0) != static_cast<ssize_t>(out.size())) {
    throw std::runtime_error("cannot write " + path.string());
  }
  return static_cast<std::uint32_t>(id);
}

// --- the exchange with the channel ----------------------------------------------------------

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// The channel's answer to our command: took effect / cleared (true) or refused (false).
// Other events of the same id (e.g. a scheduled end) are not the answer.
std::optional<bool> answer_of(const shoal_msg_FaultEvent& event, bool clearing) {
  const std::string_view description = event.description;
  if (description.starts_with("refused")) return false;
  if (clearing) {
    if (description.starts_with("cleared") || description.starts_with("cancelled")) return true;
    return std::nullopt;
  }
  return event.active ? std::optional<bool>(true) : std::nullopt;
}

}  // namespace

int domain_of_run_dir(const std::filesystem::path& run_dir) {
  const auto launcher = launcher_state_path(run_dir);
  if (std::filesystem::exists(launcher)) {
    const LauncherState state = read_launcher_state(launcher);
    if (state.domain_id > 0) return state.domain_id;
  }
  if (std::filesystem::exists(run_dir / "manifest.json")) {
    const RunFolder folder = RunFolder::open(run_dir);
    const auto& manifest = folder.manifest();
    if (manifest.contains("domain_id") && manifest["domain_id"].is_number_integer()) {
      return manifest["domain_id"].get<int>();
    }
  }
  throw UsageError(run_dir.string() + ": no domain id in launcher.json or manifest.json (a run dir of `shoal up`, "
                   "or a lockstep or realtime `shoal run` folder?); give --domain N");
}

void refuse_finished_run(const std::filesystem::path& run_dir) {
  const auto launcher = launcher_state_path(run_dir);
  if (std::filesystem::exists(launcher)) {
    const LauncherState state = read_launcher_state(launcher);
    if (state.phase == "finished") {
      throw UsageError("RUN_DIR " + run_dir.string() + ": that run has finished (launcher.json phase " +
                       "finished); its domain " + std::to_string(state.domain_id) + " may be another run's now");
    }
    if (state.supervisor_pid > 0 && !same_process_alive(state.supervisor_pid, state.supervisor_start_ticks)) {
      throw UsageError("RUN_DIR " + run_dir.string() + ": its launcher (pid " +
                       std::to_string(state.supervisor_pid) + ") is gone, so the run has ended");
    }
  }
  if (std::filesystem::exists(run_dir / "manifest.json")) {
    const RunFolder folder = RunFolder::open(run_dir);
    if (folder.manifest().value("finished", false)) {
      throw UsageError("RUN_DIR " + run_dir.string() + ": that run has finished (manifest.json)");
    }
  }
}

bool join_run_dds(const std::filesystem::path& run_dir, const std::string& identity) {
  const auto identity_dir = run_dir / "security" / identity;
  const bool secured = std::filesystem::is_directory(identity_dir);
  if (secured) ::setenv(dds::kIdentityVariable, identity_dir.c_str(), 1);
  // A run placed on hosts is reached as its launcher reaches it, from the launcher's host.
  const auto hosts_config = run_dir / "dds" / "launcher.xml";
  if (std::filesystem::exists(hosts_config)) ::setenv("CYCLONEDDS_URI", ("file://" + hosts_config.string()).c_str(), 1);
  return secured;
}

int run_fault(const FaultOptions& options, std::ostream& out) {
  if (!(options.timeout_s > 0.0 && std::isfinite(options.timeout_s))) {
    throw UsageError("--timeout: must be > 0 s");
  }
  if (!std::filesystem::is_directory(options.run_dir)) {
    throw UsageError("RUN_DIR " + options.run_dir.string() + ": not a directory");
  }
  // A run that has ended hears no more faults, and its domain may by now be another run's:
  // refused (exit 2), unless the user names the domain (--domain) as well.
  if (!options.domain_id) refuse_finished_run(options.run_dir);
  const Swarm swarm = swarm_of(options);
  std::vector<std::uint16_t> group_of;
  shoal_msg_FaultCommand command = command_of(options, swarm, group_of);
  const int domain_id = domain_of(options);
  const bool clearing = command.kind == shoal_msg_FAULT_CLEAR;
  if (!clearing) command.fault_id = next_fault_id(options.run_dir, swarm.scenario_fault_count);

  // A run of `shoal run --secure` hears only its own identities: `shoal fault` joins as the
  // run's `fault` identity, which may write FaultCommand and read FaultEvent (docs/security.md).
  const bool secured = join_run_dds(options.run_dir, "fault");
  dds::Participant participant(static_cast<dds_domainid_t>(domain_id), "shoal-fault");
  dds::Topic<shoal_msg_FaultCommand> command_topic(participant);
  dds::Topic<shoal_msg_FaultEvent> event_topic(participant);
  const dds::Qos qos = dds::Qos::lockstep();  // reliable, as the channel reads and writes them
  dds::Reader<shoal_msg_FaultEvent> events(participant, event_topic, qos);
  dds::Writer<shoal_msg_FaultCommand> writer(participant, command_topic, qos);

  // The channel's command reader and event writer, both, before anything is sent: the topics
  // are volatile, so a sample written before the match is lost. A sensor fault is physics':
  // then physics' reader and writer too (two of each).
  const std::uint32_t peers = command.kind == shoal_msg_FAULT_SENSOR ? 2 : 1;
  const auto match_deadline = Clock::now() + seconds(options.timeout_s);
  while (writer.matched() < peers || events.matched() < peers) {
    if (Clock::now() >= match_deadline) {
      std::cerr << "shoal: error: no running swarm on domain " << domain_id << " (no channel matched within "
                << options.timeout_s << " s)" << std::endl;
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // Under DDS Security a writer matches before its crypto tokens have reached the reader, and
  // a sample written in between is lost for good (measured: a command written at the match got
  // no answer in 5 s; written 1 s after it, it was answered at once). The swarm's own samples
  // come after its start gate, long after; this one-off writer waits.
  if (secured) std::this_thread::sleep_for(std::chrono::seconds(1));
  writer.write(command);

  dds::WaitSet waitset(participant);
  waitset.attach(events.condition(), 0);
  const auto event_deadline = Clock::now() + seconds(options.timeout_s);
  for (;;) {
    for (const auto& event : events.take()) {
      if (event->fault_id != command.fault_id) continue;
      const std::optional<bool> answer = answer_of(*event, clearing);
      if (!answer) continue;
      std::ostream& stream = *answer ? out : std::cerr;
      stream << "shoal: fault " << command.fault_id << " at tick " << event->k << " (t = " << event->t
             << " s): " << event->description << std::endl;
      return *answer ? 0 : 1;
    }
    const auto now = Clock::now();
    if (now >= event_deadline) break;
    waitset.wait(event_deadline - now);
  }
  std::cerr << "shoal: error: fault " << command.fault_id << " sent on domain " << domain_id
            << ", but no FaultEvent answered it within " << options.timeout_s << " s" << std::endl;
  return 1;
}

Subcommand add_fault_command(CLI::App& app) {
  auto options = std::make_shared<FaultOptions>();
  CLI::App* command = app.add_subcommand(
      "fault", "inject a channel fault into a running swarm (or clear one) and report its FaultEvent");
  command->add_option("run_dir", options->run_dir, "the run dir of `shoal up` (launcher.json)")->required();
  command->add_option("--vehicles", options->vehicles,
                      "swarm size, when the run dir holds no scenario");
  command->add_option("--scenario", options->scenario,
                      "the run's scenario (default: RUN_DIR/scenario.yaml or resolved_scenario.yaml)");
  command->add_option("--domain", options->domain_id,
                      "DDS domain id (default: launcher.json's, else manifest.json's)")
      ->check(CLI::Range(static_cast<int>(kFirstDomainId), static_cast<int>(kLastDomainId)));
  command->add_option("--timeout", options->timeout_s,
                      "[s] bound on waiting for the swarm, then for its FaultEvent")
      ->capture_default_str();
  command->require_subcommand(1);

  const auto kind = [&](const char* name, const char* help) {
    CLI::App* sub = command->add_subcommand(name, help);
    sub->fallthrough();  // --vehicles, --timeout, ... may follow the kind
    return sub;
  };
  const auto add_duration = [&](CLI::App* sub) {
    sub->add_option("--for", options->duration_s, "[s] > 0; default: until cleared");
  };
  const auto add_link = [&](CLI::App* sub, bool required) {
    auto* from = sub->add_option("--from", options->from, "sending node (rosv, v0, v1, ...)");
    auto* to = sub->add_option("--to", options->to, "receiving node");
    if (required) {
      from->required();
      to->required();
    }
    sub->add_flag("--both", options->both_ways, "also the link back (--to -> --from)");
  };

  CLI::App* cut = kind("cut", "cut the link --from -> --to (--both: both ways)");
  add_link(cut, /*required=*/true);
  add_duration(cut);

  CLI::App* silence = kind("silence", "silence a node: it neither sends nor hears");
  silence->add_option("--node", options->node, "the node")->required();
  add_duration(silence);

  CLI::App* loss = kind("loss", "override the loss probability (every link without --from/--to)");
  loss->add_option("--value", options->value, "loss probability in [0, 1]")->required();
  add_link(loss, /*required=*/false);
  add_duration(loss);

  CLI::App* latency = kind("latency", "override the extra one-way latency (every link without --from/--to)");
  latency->add_option("--value", options->value, "[s] extra latency >= 0")->required();
  add_link(latency, /*required=*/false);
  add_duration(latency);

  CLI::App* partition = kind("partition", "partition the nodes into groups (unnamed nodes: one more group)");
  partition->add_option("--group", options->groups, "comma-separated node names (repeat, >= 2)")->required();
  add_duration(partition);

  CLI::App* sensor = kind("sensor", "a sensor of --node off, stuck or garbage (physics applies it)");
  sensor->add_option("--node", options->node, "the node (rosv, v0, v1, ...)")->required();
  sensor->add_option("--sensor", options->sensor, "imu, dvl, depth, joints, obstacle; gps, heading, usbl on the ROSV")
      ->required();
  sensor->add_option("--mode", options->mode, "off, stuck, garbage")->required();
  add_duration(sensor);

  CLI::App* clear = kind("clear", "end a fault by its id");
  clear->add_option("--id", options->clear_id, "the fault id (as `shoal fault` printed it)")->required();

  return {command, [options, command] {
            for (const CLI::App* sub : command->get_subcommands()) options->kind = sub->get_name();
            return run_fault(*options, std::cout);
          }};
}

}  // namespace shoal::deploy
