#include "shoal/deploy/launcher_state.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <stdexcept>

#include "shoal/common/run_folder.hpp"
#include "shoal/deploy/process_table.hpp"

namespace shoal::deploy {
namespace {

using nlohmann::json;

constexpr int kStateVersion = 1;

const InstanceStatus kAllStatuses[] = {InstanceStatus::pending,    InstanceStatus::running,
                                       InstanceStatus::restarting, InstanceStatus::exited,
                                       InstanceStatus::killed,     InstanceStatus::failed};

template <typename T>
json optional_json(const std::optional<T>& value) {
  return value ? json(*value) : json(nullptr);
}

template <typename T>
std::optional<T> optional_from(const json& object, const char* key) {
  const auto found = object.find(key);
  if (found == object.end() || found->is_null()) return std::nullopt;
  return found->get<T>();
}

json to_json(const InstanceRecord& record) {
  return {{"name", record.name},
          {"service", record.service},
          {"replica", record.replica},
          {"status", instance_status_name(record.status)},
          {"pid", record.pid},
          {"pgid", record.pgid},
          {"pgids", record.pgids},
          {"start_ticks", record.start_ticks},
          {"exit_code", optional_json(record.exit_code)},
          {"signal", optional_json(record.signal)},
          {"restarts", record.restarts},
          {"started_at", optional_json(record.started_at)},
          {"ended_at", optional_json(record.ended_at)},
          {"max_rss_kb", optional_json(record.max_rss_kb)},
          {"max_rss_exact", record.max_rss_exact},
          {"log", record.log.string()},
          {"command", record.command}};
}

InstanceStatus status_from(const std::string& name) {
  for (const auto status : kAllStatuses) {
    if (name == instance_status_name(status)) return status;
  }
  throw std::runtime_error("unknown instance status '" + name + "'");
}

InstanceRecord record_from(const json& object) {
  InstanceRecord record;
  record.name = object.at("name").get<std::string>();
  record.service = object.value("service", record.name);
  record.replica = object.value("replica", 0);
  record.status = status_from(object.at("status").get<std::string>());
  record.pid = object.value("pid", 0);
  record.pgid = object.value("pgid", 0);
  record.pgids = object.value("pgids", std::vector<pid_t>{});
  record.start_ticks = object.value("start_ticks", std::uint64_t{0});
  record.exit_code = optional_from<int>(object, "exit_code");
  record.signal = optional_from<int>(object, "signal");
  record.restarts = object.value("restarts", 0);
  record.started_at = optional_from<double>(object, "started_at");
  record.ended_at = optional_from<double>(object, "ended_at");
  record.max_rss_kb = optional_from<long>(object, "max_rss_kb");
  record.max_rss_exact = object.value("max_rss_exact", false);
  record.log = object.value("log", std::string());
  record.command = object.value("command", std::vector<std::string>{});
  return record;
}

}  // namespace

const char* instance_status_name(InstanceStatus status) {
  switch (status) {
    case InstanceStatus::pending: return "pending";
    case InstanceStatus::running: return "running";
    case InstanceStatus::restarting: return "restarting";
    case InstanceStatus::exited: return "exited";
    case InstanceStatus::killed: return "killed";
    case InstanceStatus::failed: return "failed";
  }
  return "pending";
}

std::filesystem::path launcher_state_path(const std::filesystem::path& run_dir) {
  return run_dir / "launcher.json";
}

void write_launcher_state(const std::filesystem::path& file, const LauncherState& state) {
  json instances = json::array();
  for (const auto& record : state.instances) instances.push_back(to_json(record));
  const json document = {
      {"version", kStateVersion},
      {"supervisor",
       {{"pid", state.supervisor_pid},
        {"start_ticks", state.supervisor_start_ticks},
        {"max_rss_kb", state.supervisor_max_rss_kb}}},
      {"phase", state.phase},
      {"manifest", state.manifest.string()},
      {"run_dir", state.run_dir.string()},
      {"domain_id", state.domain_id},
      {"grace_period_s", state.grace_period_s},
      {"started_at", state.started_at},
      {"updated_at", state.updated_at},
      {"exit_code", optional_json(state.exit_code)},
      {"instances", instances}};
  try {
    shoal::write_file_atomically(file, document.dump(2) + "\n");
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write the state file " + file.string() + ": " + e.what());
  }
}

LauncherState read_launcher_state(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("no state file " + file.string() + " (is a run up there?)");
  try {
    const json document = json::parse(in);
    if (document.value("version", 0) != kStateVersion) {
      throw std::runtime_error("unsupported version " + document.value("version", json()).dump());
    }
    LauncherState state;
    state.supervisor_pid = document.at("supervisor").at("pid").get<pid_t>();
    state.supervisor_start_ticks = document.at("supervisor").value("start_ticks", std::uint64_t{0});
    state.supervisor_max_rss_kb = document.at("supervisor").value("max_rss_kb", 0L);
    state.phase = document.at("phase").get<std::string>();
    state.manifest = document.value("manifest", std::string());
    state.run_dir = document.value("run_dir", std::string());
    state.domain_id = document.value("domain_id", 0);
    state.grace_period_s = document.value("grace_period_s", 5.0);
    state.started_at = document.value("started_at", 0.0);
    state.updated_at = document.value("updated_at", 0.0);
    state.exit_code = optional_from<int>(document, "exit_code");
    for (const auto& instance : document.at("instances")) {
      state.instances.push_back(record_from(instance));
    }
    return state;
  } catch (const std::exception& e) {
    throw std::runtime_error("bad state file " + file.string() + ": " + e.what());
  }
}

std::string status_text(const InstanceRecord& record) {
  switch (record.status) {
    case InstanceStatus::exited:
      return "exited " + std::to_string(record.exit_code.value_or(-1));
    case InstanceStatus::killed:
      return "killed " + (record.signal ? signal_name(*record.signal) : std::string("?"));
    default:
      return instance_status_name(record.status);
  }
}

bool supervisor_alive(const LauncherState& state) {
  if (state.supervisor_start_ticks == 0) return process_alive(state.supervisor_pid);
  return same_process_alive(state.supervisor_pid, state.supervisor_start_ticks);
}

double unix_time_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace shoal::deploy
