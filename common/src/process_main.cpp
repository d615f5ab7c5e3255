#include "shoal/common/process_main.hpp"

#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>

#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <iostream>

#include "shoal/common/logging.hpp"
#include "shoal/common/yaml_reader.hpp"

namespace shoal {
namespace {

// The process's own peak RSS, VmHWM of /proc/self/status: the figure the launcher cannot have,
// since wait4's ru_maxrss of a child is floored at the launcher's own peak (launcher_state.hpp).
void log_own_peak_rss() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) {
      spdlog::info("peak RSS (VmHWM, this process's own): {}", line.substr(line.find_first_not_of(" \t", 6)));
      return;
    }
  }
}

}  // namespace

bool die_with_supervisor() {
  const char* text = std::getenv(kSupervisorPidVariable);
  if (text == nullptr || *text == '\0') return true;
  char* end = nullptr;
  const long supervisor = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || supervisor <= 1) return true;
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  // The supervisor may have died between starting this process and the prctl above: then this
  // process is already someone else's child, and no signal will come.
  return ::getppid() == static_cast<pid_t>(supervisor);
}

int process_main(int argc, const char* const* argv, const ProcessMainSpec& spec,
                 const std::function<int(const ProcessContext&)>& run) {
  if (!die_with_supervisor()) {
    std::cerr << spec.program << ": the supervisor that started it has gone; not starting\n";
    return kExitRuntimeFailure;
  }
  CLI::App app{spec.program + ": " + spec.description};
  ProcessContext context;
  std::filesystem::path scenario_file;
  std::vector<std::string> overrides;
  app.add_option("--scenario", scenario_file, "scenario YAML file");
  app.add_option("--set", overrides, "override a scenario value by its dotted key (repeat)");
  add_process_options(app, context.process, spec.default_name);
  if (spec.add_options) spec.add_options(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);  // prints help, version or the error
    return code == 0 ? 0 : kExitInvalidInput;
  }
  if (spec.subcommand) {
    try {
      if (const std::optional<int> code = spec.subcommand()) return *code;
    } catch (const std::exception& error) {
      std::cerr << spec.program << ": " << error.what() << '\n';
      return kExitRuntimeFailure;
    }
  }

  // A bad scenario or option is refused before anything starts.
  try {
    if (scenario_file.empty()) throw CLI::RequiredError("--scenario");
    context.scenario = load_scenario(scenario_file, overrides);
    if (app.get_option("--watchdog-s")->count() == 0) context.process.watchdog_s = context.scenario.run.watchdog_s;
    if (spec.prepare) spec.prepare(context);
  } catch (const CLI::Error& error) {
    std::cerr << spec.program << ": " << error.what() << '\n';
    return kExitInvalidInput;
  } catch (const ConfigError& error) {
    std::cerr << spec.program << ": " << error.what() << '\n';
    return kExitInvalidInput;
  }

  init_logging(context.process.name, context.process.run_dir);
  int code = kExitRuntimeFailure;
  try {
    code = run(context);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
  }
  log_own_peak_rss();
  return code;
}

}  // namespace shoal
