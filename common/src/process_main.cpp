#include "shoal/common/process_main.hpp"

#include <spdlog/spdlog.h>

#include <exception>
#include <filesystem>
#include <iostream>

#include "shoal/common/logging.hpp"
#include "shoal/common/yaml_reader.hpp"

namespace shoal {

int process_main(int argc, const char* const* argv, const ProcessMainSpec& spec,
                 const std::function<int(const ProcessContext&)>& run) {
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
  try {
    return run(context);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return kExitRuntimeFailure;
  }
}

}  // namespace shoal
