// `shoal down`: ask the run's supervisor to tear down (SIGTERM) and wait for it; if it is
// gone, or does not finish in time, kill the recorded process groups directly.
#include <signal.h>

#include <chrono>
#include <iostream>
#include <set>
#include <thread>

#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/launcher_state.hpp"
#include "shoal/deploy/process_table.hpp"

namespace shoal::deploy {
namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

template <typename Done>
bool wait_until(Clock::time_point deadline, Done done) {
  for (;;) {
    if (done()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// The living processes of the run: members of a recorded process group that are the
// recorded group leader itself (same start time) or carry the run's SHOAL_RUN_DIR. A pid
// reused by someone else's process matches neither.
std::set<pid_t> run_processes(const LauncherState& state) {
  std::set<pid_t> groups;
  std::set<pid_t> verified_groups;
  for (const auto& record : state.instances) {
    groups.insert(record.pgids.begin(), record.pgids.end());
    if (record.pgid > 1 && record.start_ticks != 0 &&
        same_process_alive(record.pgid, record.start_ticks)) {
      verified_groups.insert(record.pgid);
    }
  }
  std::set<pid_t> processes;
  for (const auto& process : list_processes()) {
    if (process.state == 'Z' || !groups.count(process.pgid)) continue;
    if (verified_groups.count(process.pgid) ||
        process_environment_value(process.pid, "SHOAL_RUN_DIR") == state.run_dir.string()) {
      processes.insert(process.pid);
    }
  }
  return processes;
}

void signal_all(const std::set<pid_t>& processes, int signal_number) {
  for (const pid_t pid : processes) ::kill(pid, signal_number);
}

// SIGTERM (and SIGCONT, for stopped ones), the grace period, then SIGKILL. True when none is
// left.
bool kill_run_processes(const LauncherState& state) {
  auto left = run_processes(state);
  if (left.empty()) return true;
  std::cerr << "shoal: stopping " << left.size() << " process(es) the supervisor left behind"
            << std::endl;
  signal_all(left, SIGTERM);
  signal_all(left, SIGCONT);
  if (wait_until(after(state.grace_period_s), [&] { return run_processes(state).empty(); })) {
    return true;
  }
  signal_all(run_processes(state), SIGKILL);
  if (wait_until(after(5), [&] { return run_processes(state).empty(); })) return true;
  std::cerr << "shoal: " << run_processes(state).size() << " process(es) still alive after SIGKILL"
            << std::endl;
  return false;
}

}  // namespace

int run_down(const DownOptions& options) {
  const auto run_dir = std::filesystem::absolute(options.run_dir).lexically_normal();
  const auto file = launcher_state_path(run_dir);
  if (!std::filesystem::exists(file)) {
    std::cerr << "shoal: no run in " << run_dir.string() << " (no launcher.json)" << std::endl;
    return 1;
  }
  auto state = read_launcher_state(file);

  if (supervisor_alive(state)) {
    std::cerr << "shoal: stopping the run in " << run_dir.string() << " (supervisor pid "
              << state.supervisor_pid << ")" << std::endl;
    ::kill(state.supervisor_pid, SIGTERM);
    const auto deadline = after(state.grace_period_s + options.timeout_s);
    if (!wait_until(deadline, [&] { return !supervisor_alive(state); })) {
      std::cerr << "shoal: the supervisor did not finish within "
                << state.grace_period_s + options.timeout_s << " s; killing it" << std::endl;
      ::kill(state.supervisor_pid, SIGKILL);
      wait_until(after(5), [&] { return !supervisor_alive(state); });
    }
    // What it wrote last (every pgid it ever used), for the check below.
    try {
      state = read_launcher_state(file);
    } catch (const std::exception&) {
    }
  } else if (state.phase != "finished") {
    std::cerr << "shoal: the supervisor (pid " << state.supervisor_pid
              << ") is gone; stopping the recorded processes" << std::endl;
  }

  const bool clean = kill_run_processes(state);
  if (state.phase != "finished") {
    state.phase = "finished";
    state.updated_at = unix_time_now();
    write_launcher_state(file, state);
  }
  if (clean) std::cerr << "shoal: the run in " << run_dir.string() << " is down" << std::endl;
  return clean ? 0 : 1;
}

Subcommand add_down_command(CLI::App& app) {
  auto options = std::make_shared<DownOptions>();
  CLI::App* command = app.add_subcommand("down", "tear down the run started by `shoal up`");
  command->add_option("--run-dir", options->run_dir, "run folder of the run")->capture_default_str();
  command->add_option("--timeout", options->timeout_s,
                      "seconds to wait for the supervisor beyond its grace period")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  return {command, [options] { return run_down(*options); }};
}

}  // namespace shoal::deploy
