#pragma once
// The state file <run-dir>/launcher.json: what the supervisor of `shoal up` is running, so
// that `shoal down`, `ps` and `logs` (other processes) can find it. The supervisor rewrites it
// atomically (temp file + rename) on every change. Layout (version 1):
//
//   { "version": 1,
//     "supervisor": {"pid": 4242, "start_ticks": 123456,    // start_ticks: /proc/<pid>/stat
//                    "max_rss_kb": 14200},                  // its own peak RSS so far [kB]
//     "phase": "running",             // starting | running | stopping | finished
//     "manifest": "/abs/run.yaml", "run_dir": "/abs/.shoal", "domain_id": 7,
//     "grace_period_s": 5.0,
//     "started_at": 1718000000.25, "updated_at": 1718000003.5,   // Unix time [s]
//     "exit_code": null,              // the supervisor's exit code once finished
//     "instances": [
//       { "name": "follower-3", "service": "follower", "replica": 3,
//         "status": "running",        // pending | running | restarting | exited | killed | failed
//         "pid": 4250, "pgid": 4250, "pgids": [4250],   // pgids: one per start, for clean-up
//         "start_ticks": 123470,
//         "exit_code": null, "signal": null, "restarts": 0,
//         "started_at": 1718000000.5, "ended_at": null,
//         "max_rss_kb": null,         // peak RSS [kB] (wait4's ru_maxrss), see below
//         "max_rss_exact": false,     // max_rss_kb is the instance's own peak, not a bound
//         "log": "/abs/.shoal/logs/follower-3.log",
//         "command": ["/abs/bin/shoal-vehicle", "--id", "3"] } ] }
//
// max_rss_kb of an instance is null until one of its starts has been reaped, then the largest
// ru_maxrss over its starts. Linux carries the spawning process's high-water mark across
// posix_spawn's exec into the child's ru_maxrss, so the figure is max(the instance's own peak,
// the supervisor's peak when it started it): a value at or below supervisor.max_rss_kb is only
// an upper bound of the instance's own peak, and max_rss_exact says which it is (true when the
// figure was above the supervisor's own peak as it reaped the start: then the floor cannot be
// what it shows). An instance's own peak when it is smaller than the launcher's is in its log,
// the line "peak RSS" it writes as it ends (process_main, VmHWM). The fields were added within
// version 1; a file without them reads as null and false (instances) and 0 (supervisor).
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shoal::deploy {

enum class InstanceStatus { pending, running, restarting, exited, killed, failed };

const char* instance_status_name(InstanceStatus status);

struct InstanceRecord {
  std::string name;
  std::string service;
  int replica = 0;
  InstanceStatus status = InstanceStatus::pending;
  pid_t pid = 0;   // the latest start's pid (kept after it ended)
  pid_t pgid = 0;  // the latest start's process group
  std::uint64_t start_ticks = 0;  // the latest start's /proc start time (tells a reused pid apart)
  std::vector<pid_t> pgids;  // every process group this instance had in the run
  std::optional<int> exit_code;  // set when it exited
  std::optional<int> signal;     // set when a signal killed it
  int restarts = 0;
  std::optional<double> started_at;  // Unix time [s] of the latest start
  std::optional<double> ended_at;    // Unix time [s] of the latest end
  // [kB] the largest ru_maxrss (wait4) of its reaped starts; unset until one was reaped
  std::optional<long> max_rss_kb;
  // max_rss_kb is above the supervisor's own peak when it was reaped, so it is the instance's
  // own peak; false: only an upper bound of it (see above)
  bool max_rss_exact = false;
  std::filesystem::path log;
  std::vector<std::string> command;
};

struct LauncherState {
  pid_t supervisor_pid = 0;
  std::uint64_t supervisor_start_ticks = 0;
  long supervisor_max_rss_kb = 0;  // [kB] the supervisor's own peak RSS so far; 0 = unknown
  std::string phase = "starting";
  std::filesystem::path manifest;
  std::filesystem::path run_dir;
  int domain_id = 0;
  double grace_period_s = 5;  // [s]
  double started_at = 0;      // Unix time [s]
  double updated_at = 0;      // Unix time [s]
  std::optional<int> exit_code;
  std::vector<InstanceRecord> instances;
};

// <run_dir>/launcher.json
std::filesystem::path launcher_state_path(const std::filesystem::path& run_dir);

// Writes the state atomically; throws std::runtime_error naming the file when it cannot.
void write_launcher_state(const std::filesystem::path& file, const LauncherState& state);

// Reads a state file; throws std::runtime_error naming the file when it is missing or bad.
LauncherState read_launcher_state(const std::filesystem::path& file);

// What `ps` shows: "pending", "running", "restarting", "exited 3", "killed SIGKILL", "failed".
std::string status_text(const InstanceRecord& record);

// True when the recorded supervisor is still the living process that wrote the file.
bool supervisor_alive(const LauncherState& state);

// Unix time now [s].
double unix_time_now();

}  // namespace shoal::deploy
