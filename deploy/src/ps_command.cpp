// `shoal ps`: the run's instances as a table, from launcher.json.
#include <algorithm>
#include <iomanip>
#include <iostream>

#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/launcher_state.hpp"
#include "shoal/deploy/process_table.hpp"

namespace shoal::deploy {
namespace {

// 42s, 3m07s, 1h02m03s, 2d04h.
std::string format_uptime(double seconds) {
  const long total = std::max(0L, static_cast<long>(seconds));
  const long days = total / 86400, hours = total / 3600 % 24, minutes = total / 60 % 60,
             secs = total % 60;
  char text[32];
  if (days > 0) {
    std::snprintf(text, sizeof text, "%ldd%02ldh", days, hours);
  } else if (hours > 0) {
    std::snprintf(text, sizeof text, "%ldh%02ldm%02lds", hours, minutes, secs);
  } else if (minutes > 0) {
    std::snprintf(text, sizeof text, "%ldm%02lds", minutes, secs);
  } else {
    std::snprintf(text, sizeof text, "%lds", secs);
  }
  return text;
}

}  // namespace

int run_ps(const PsOptions& options, std::ostream& out) {
  const auto run_dir = std::filesystem::absolute(options.run_dir).lexically_normal();
  const auto state = read_launcher_state(launcher_state_path(run_dir));
  const bool supervised = supervisor_alive(state);
  out << "run " << run_dir.string() << ": supervisor pid " << state.supervisor_pid << " "
      << (supervised ? "running" : "not running") << ", phase " << state.phase << ", domain "
      << state.domain_id << "\n";

  std::size_t name_width = std::string("INSTANCE").size();
  for (const auto& record : state.instances) name_width = std::max(name_width, record.name.size());
  const auto row = [&](const std::string& name, const std::string& pid, const std::string& status,
                       const std::string& restarts, const std::string& uptime) {
    out << std::left << std::setw(static_cast<int>(name_width) + 2) << name << std::setw(9) << pid
        << std::setw(17) << status << std::setw(10) << restarts << uptime << "\n";
  };
  row("INSTANCE", "PID", "STATE", "RESTARTS", "UPTIME");
  const double now = unix_time_now();
  for (const auto& record : state.instances) {
    std::string status = status_text(record);
    std::string uptime = "-";
    if (record.status == InstanceStatus::running) {
      // A run whose supervisor died may list processes that are long gone.
      if (!process_alive(record.pid)) {
        status = "lost";
      } else if (record.started_at) {
        uptime = format_uptime(now - *record.started_at);
      }
    }
    row(record.name, record.pid > 0 ? std::to_string(record.pid) : "-", status,
        std::to_string(record.restarts), uptime);
  }
  return 0;
}

Subcommand add_ps_command(CLI::App& app) {
  auto options = std::make_shared<PsOptions>();
  CLI::App* command = app.add_subcommand("ps", "list the run's instances and their state");
  command->add_option("--run-dir", options->run_dir, "run folder of the run")->capture_default_str();
  return {command, [options] { return run_ps(*options, std::cout); }};
}

}  // namespace shoal::deploy
