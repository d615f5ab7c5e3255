#pragma once
// The compose-style supervisor behind `shoal up`: starts the instances in start order, each in
// its own process group with its log file, reports every exit at once (one line on the report
// stream and every ExitObserver), applies restart policies, and tears the whole run down on
// request. Linux only; POSIX processes, a self-pipe for SIGCHLD/SIGINT/SIGTERM/SIGHUP.
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "shoal/deploy/instances.hpp"
#include "shoal/deploy/launcher_state.hpp"

namespace shoal::deploy {

// How one start of an instance ended.
struct InstanceExit {
  std::string instance;           // instance name, e.g. follower-3
  pid_t pid = 0;                  // 0 when the process could not be started at all
  std::optional<int> exit_code;   // set when it exited (127 when it could not be started)
  std::optional<int> signal;      // set when a signal killed it
  std::chrono::system_clock::time_point wall_time;  // when the supervisor saw it end
  double run_time_s = 0;          // [s] from its start to its end
  int restarts = 0;               // restarts before this start
  bool will_restart = false;      // the restart policy starts it again
  bool during_teardown = false;   // it ended because the run was being torn down

  // "exited with status 0" or "killed by signal 9 (SIGKILL)".
  std::string describe() const;
};

// Told about every exit, on the supervisor's thread, right after it is reaped. Must not block
// (a DDS publication of ProcessExit is fine); an exception is reported and otherwise ignored.
class ExitObserver {
 public:
  virtual ~ExitObserver() = default;
  virtual void on_exit(const InstanceExit& exit) = 0;
};

struct SupervisorOptions {
  std::filesystem::path run_dir;        // logs go to <run_dir>/logs, state to launcher.json
  double grace_period_s = 5;            // [s] from SIGTERM to SIGKILL at teardown, >= 0
  std::ostream* report = nullptr;       // exit lines; nullptr = std::cerr
  // Become a child subreaper (prctl), so a daemonising grandchild that left its process group
  // is re-parented here and torn down too. Leave off when the supervisor shares its process
  // with other code that forks (tests): reaping then also takes orphans.
  bool adopt_orphans = false;
  // Recorded in the state file only.
  std::filesystem::path manifest;
  int domain_id = 0;
};

// One run. Only one Supervisor may run at a time per process (it owns the signal handlers
// while run() executes).
class Supervisor {
 public:
  Supervisor(std::vector<Instance> instances, SupervisorOptions options);
  ~Supervisor();  // tears down whatever still runs; never throws
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Observers must outlive run().
  void add_observer(ExitObserver& observer);

  // Starts every instance in start order and supervises until every one has ended (and will
  // not restart), or SIGINT/SIGTERM/SIGHUP arrives, or request_stop() is called; then tears
  // down what is left (SIGTERM and SIGCONT to every process group, SIGKILL after the grace
  // period; a second signal skips the grace) and reaps it. on_all_started runs once, when
  // every instance has been started. Returns 0 when every instance ended with status 0, 1
  // when one did not, 128 + signal when a signal stopped the run (143 for request_stop()).
  int run(const std::function<void()>& on_all_started = {});

  // Stops a running run() from any thread or a signal handler (async-signal-safe).
  void request_stop();

  // The state as last written to launcher.json.
  LauncherState state() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal::deploy
