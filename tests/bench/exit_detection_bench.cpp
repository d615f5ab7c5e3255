// How fast the supervisor sees a child die (issue 15: target 300 ms): 20 trials, each a child
// (/bin/sleep) killed with SIGKILL at a noted wall time; the ExitObserver notes when the
// supervisor reaped it. Prints every latency and their p50 and p99 (nearest rank), for
// docs/reliability.md. A scripted benchmark: it prints figures and asserts nothing about them.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>
#include <vector>

#include "shoal/deploy/supervisor.hpp"
#include "test_support.hpp"

using namespace shoal;
using namespace std::chrono_literals;

namespace {

class ExitClock final : public deploy::ExitObserver {
 public:
  void on_exit(const deploy::InstanceExit& exit) override {
    if (!exit.during_teardown) seen_ = exit.wall_time;
  }
  std::chrono::system_clock::time_point seen() const { return seen_; }

 private:
  std::chrono::system_clock::time_point seen_{};
};

// [ms] from SIGKILL to the supervisor's report of the exit, for one child.
double one_trial(const std::filesystem::path& run_dir) {
  deploy::Instance sleeper;
  sleeper.name = "sleeper";
  sleeper.service = "sleeper";
  sleeper.binary = "/bin/sleep";
  sleeper.args = {"100"};
  deploy::SupervisorOptions options;
  options.run_dir = run_dir;
  options.grace_period_s = 1;
  std::ostringstream quiet;
  options.report = &quiet;
  deploy::Supervisor supervisor({sleeper}, options);
  ExitClock clock;
  supervisor.add_observer(clock);
  std::thread run([&] { supervisor.run(); });
  pid_t pid = 0;
  for (int i = 0; i < 2000 && pid == 0; ++i) {
    for (const auto& instance : supervisor.state().instances) {
      if (instance.status == deploy::InstanceStatus::running) pid = instance.pid;
    }
    std::this_thread::sleep_for(1ms);
  }
  if (pid == 0) {
    supervisor.request_stop();
    run.join();
    return NAN;
  }
  std::this_thread::sleep_for(20ms);  // the supervisor is back in its wait
  const auto killed = std::chrono::system_clock::now();
  ::kill(pid, SIGKILL);
  run.join();  // the only instance ended: run() returns
  return std::chrono::duration<double, std::milli>(clock.seen() - killed).count();
}

}  // namespace

int main() {
  test::TempDir dir;
  std::vector<double> ms;
  for (int trial = 0; trial < 20; ++trial) {
    ms.push_back(one_trial(dir.path() / ("trial-" + std::to_string(trial))));
    std::printf("trial %2d: %.3f ms\n", trial, ms.back());
  }
  std::sort(ms.begin(), ms.end());
  const auto rank = [&](double p) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(std::ceil(p * ms.size())) - 1)]; };
  std::printf("SIGKILL to exit seen, 20 trials: p50 %.3f ms, p99 %.3f ms, max %.3f ms\n", rank(0.5), rank(0.99), ms.back());
  return std::all_of(ms.begin(), ms.end(), [](double v) { return std::isfinite(v); }) ? 0 : 1;
}
