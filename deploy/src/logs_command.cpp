// `shoal logs`: the instances' log files, each line prefixed with its instance name; -f keeps
// following them until the run's supervisor has ended.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <thread>

#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/launcher_state.hpp"

namespace shoal::deploy {
namespace {

// One log being read: how far, and the unfinished last line.
struct LogCursor {
  std::string instance;
  std::string service;
  std::filesystem::path file;
  std::uintmax_t offset = 0;
  std::string partial;
};

std::vector<LogCursor> all_logs(const std::filesystem::path& run_dir,
                                const std::optional<LauncherState>& state) {
  std::vector<LogCursor> logs;
  if (state) {
    for (const auto& record : state->instances) {
      logs.push_back({record.name, record.service, record.log, 0, {}});
    }
    return logs;
  }
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(run_dir / "logs", error)) {
    if (entry.path().extension() != ".log") continue;
    const std::string name = entry.path().stem().string();
    logs.push_back({name, name, entry.path(), 0, {}});
  }
  std::sort(logs.begin(), logs.end(),
            [](const LogCursor& a, const LogCursor& b) { return a.instance < b.instance; });
  return logs;
}

// The logs of the named instances or services, in the run's order; all when none is named.
std::vector<LogCursor> select_logs(std::vector<LogCursor> logs, const std::vector<std::string>& names) {
  if (names.empty()) return logs;
  for (const auto& name : names) {
    const bool known = std::any_of(logs.begin(), logs.end(), [&](const LogCursor& log) {
      return log.instance == name || log.service == name;
    });
    if (!known) {
      std::string list;
      for (const auto& log : logs) list += (list.empty() ? "" : ", ") + log.instance;
      throw UsageError("no instance or service '" + name + "' in the run; instances: " + list);
    }
  }
  std::erase_if(logs, [&](const LogCursor& log) {
    return std::none_of(names.begin(), names.end(),
                        [&](const std::string& name) { return log.instance == name || log.service == name; });
  });
  return logs;
}

// Prints whatever the log gained since the last call; `flush_partial` also prints an
// unfinished last line.
void print_new(LogCursor& log, std::size_t width, std::ostream& out, bool flush_partial) {
  std::error_code error;
  const auto size = std::filesystem::file_size(log.file, error);
  if (error) return;
  if (size < log.offset) log.offset = 0;  // a new run truncated it
  if (size > log.offset) {
    std::ifstream in(log.file, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(log.offset));
    std::string chunk(size - log.offset, '\0');
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    chunk.resize(static_cast<std::size_t>(in.gcount()));
    log.offset += chunk.size();
    log.partial += chunk;
  }
  std::size_t start = 0;
  for (std::size_t end; (end = log.partial.find('\n', start)) != std::string::npos; start = end + 1) {
    out << std::left << std::setw(static_cast<int>(width)) << log.instance << " | "
        << std::string_view(log.partial).substr(start, end - start) << "\n";
  }
  log.partial.erase(0, start);
  if (flush_partial && !log.partial.empty()) {
    out << std::left << std::setw(static_cast<int>(width)) << log.instance << " | " << log.partial
        << "\n";
    log.partial.clear();
  }
  out.flush();
}

}  // namespace

int run_logs(const LogsOptions& options, std::ostream& out) {
  const auto run_dir = std::filesystem::absolute(options.run_dir).lexically_normal();
  const auto state_file = launcher_state_path(run_dir);
  std::optional<LauncherState> state;
  if (std::filesystem::exists(state_file)) state = read_launcher_state(state_file);
  auto logs = select_logs(all_logs(run_dir, state), options.names);
  if (logs.empty()) {
    std::cerr << "shoal: no logs in " << (run_dir / "logs").string() << std::endl;
    return 1;
  }
  std::size_t width = 0;
  for (const auto& log : logs) width = std::max(width, log.instance.size());

  for (auto& log : logs) print_new(log, width, out, !options.follow);
  if (!options.follow || !state) return 0;

  // Follow until the supervisor has ended, then print what is left.
  for (bool running = true; running;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    running = supervisor_alive(*state);
    for (auto& log : logs) print_new(log, width, out, !running);
  }
  return 0;
}

Subcommand add_logs_command(CLI::App& app) {
  auto options = std::make_shared<LogsOptions>();
  CLI::App* command = app.add_subcommand("logs", "print the instances' logs, prefixed by name");
  command->add_option("--run-dir", options->run_dir, "run folder of the run")->capture_default_str();
  command->add_flag("-f,--follow", options->follow, "keep printing new lines until the run ends");
  command->add_option("names", options->names, "instances or services (default: all)");
  return {command, [options] { return run_logs(*options, std::cout); }};
}

}  // namespace shoal::deploy
