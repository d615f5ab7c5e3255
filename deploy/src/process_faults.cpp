#include "shoal/deploy/process_faults.hpp"

#include <signal.h>

#include <chrono>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "shoal/deploy/launcher_state.hpp"

namespace shoal::deploy {

ProcessFaultInjector::ProcessFaultInjector(const Scenario& scenario, std::filesystem::path run_dir)
    : run_dir_(std::move(run_dir)) {
  for (std::size_t i = 0; i < scenario.faults.size(); ++i) {
    if (is_process_fault(scenario.faults[i].kind)) faults_.push_back({.id = i + 1, .fault = scenario.faults[i]});
  }
  if (faults_.empty()) return;
  csv_.open(run_dir_ / "launcher_faults.csv");
  csv_ << "k,t,source,kind,subject,description\n" << std::flush;
  thread_ = std::thread([this] { loop(); });
}

ProcessFaultInjector::~ProcessFaultInjector() { stop(); }

void ProcessFaultInjector::stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  thread_.join();
  for (Pending& p : faults_) {
    if (p.fault.kind == FaultKind::kStop && p.started && !p.done && p.pid > 0) {
      ::kill(p.pid, SIGCONT);
      p.done = true;
      row(last_k_, last_t_s_, p, "run ended: SIGCONT to " + *p.fault.node + " (pid " + std::to_string(p.pid) + ")");
    }
  }
}

void ProcessFaultInjector::loop() {
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::ifstream in(run_dir_ / "progress.json");
    if (!in) continue;
    const nlohmann::json progress = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (!progress.is_object()) continue;
    step(progress.value("k", std::uint64_t{0}), progress.value("t", 0.0));
  }
}

pid_t ProcessFaultInjector::running_pid(const std::string& node) const {
  try {
    for (const InstanceRecord& instance : read_launcher_state(launcher_state_path(run_dir_)).instances) {
      if (instance.name == node && instance.status == InstanceStatus::running) return instance.pid;
    }
  } catch (const std::exception&) {
  }
  return 0;
}

void ProcessFaultInjector::step(std::uint64_t k, double t_s) {
  last_k_ = k;
  last_t_s_ = t_s;
  for (Pending& p : faults_) {
    if (p.done) continue;
    const std::string& node = *p.fault.node;
    if (!p.started && t_s >= p.fault.at_s) {
      p.started = true;
      p.pid = running_pid(node);
      if (p.pid <= 0) {
        p.done = true;
        row(k, t_s, p, "refused: " + node + " is not running");
        continue;
      }
      const bool kill = p.fault.kind == FaultKind::kKill;
      ::kill(p.pid, kill ? SIGKILL : SIGSTOP);
      row(k, t_s, p, std::string("started: ") + (kill ? "SIGKILL" : "SIGSTOP") + " to " + node + " (pid " +
                         std::to_string(p.pid) + ")");
      if (kill) p.done = true;
    } else if (p.started && p.fault.kind == FaultKind::kStop && t_s >= p.fault.at_s + *p.fault.duration_s) {
      ::kill(p.pid, SIGCONT);
      p.done = true;
      row(k, t_s, p, "ended: SIGCONT to " + node + " (pid " + std::to_string(p.pid) + ")");
    }
  }
}

void ProcessFaultInjector::row(std::uint64_t k, double t_s, const Pending& p, const std::string& description) {
  spdlog::info("t {:.2f} s: fault {} {}", t_s, p.id, description);
  std::ostringstream line;
  line << k << ',' << t_s << ",launcher," << to_string(p.fault.kind) << ',' << p.id << ',' << description
       << " (scenario)\n";
  csv_ << line.str() << std::flush;
}

}  // namespace shoal::deploy
