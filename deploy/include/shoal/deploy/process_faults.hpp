#pragma once
// Process faults of a scenario (issue 14; scenario Fault kinds kill and stop), applied by
// `shoal run` to its own children while they run: SIGKILL to an agent, or SIGSTOP and SIGCONT
// once duration_s has passed. The scenario loader has refused them in modes that cannot have
// them (kill: not inprocess; stop: realtime only).
//
// Time: the injector follows progress.json (physics writes it every simulated second), so a
// fault lands within a simulated second after its at_s (in lockstep, where a second of the
// swarm is ~50 ms of wall time, often in the same second: the tick it took effect is in the
// records, not chosen by the scenario, so a lockstep run with a process fault is not
// reproducible bit for bit). The pid is the instance's (named after its node: rosv, v0, …)
// in launcher.json.
//
// Records: every signal is a row of launcher_faults.csv in the run folder, with faults.csv's
// columns (k, t, source = launcher, kind, subject = the fault id, description), written and
// flushed as it is sent: "started: SIGKILL to v2 (pid 1234) (scenario)", "ended: SIGCONT to
// v1 (pid 1235) (scenario)". A fault whose process is not running when it is due is a row too
// ("refused: v2 is not running"). Physics's own rows say what followed (agent_exit).
#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "shoal/common/scenario.hpp"

namespace shoal::deploy {

class ProcessFaultInjector {
 public:
  // Starts the thread when the scenario has process faults; otherwise does nothing.
  ProcessFaultInjector(const Scenario& scenario, std::filesystem::path run_dir);
  ~ProcessFaultInjector();
  ProcessFaultInjector(const ProcessFaultInjector&) = delete;
  ProcessFaultInjector& operator=(const ProcessFaultInjector&) = delete;

  // Ends the thread; a process still stopped is resumed (so the run can be torn down).
  void stop();

 private:
  struct Pending {
    std::uint64_t id = 0;
    Fault fault;
    bool started = false;
    bool done = false;
    pid_t pid = 0;
  };
  void loop();
  void step(std::uint64_t k, double t_s);
  void row(std::uint64_t k, double t_s, const Pending& p, const std::string& description);
  pid_t running_pid(const std::string& node) const;

  std::filesystem::path run_dir_;
  std::vector<Pending> faults_;
  std::ofstream csv_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::uint64_t last_k_ = 0;
  double last_t_s_ = 0.0;
};

}  // namespace shoal::deploy
