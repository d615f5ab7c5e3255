// shoal-rosv: the surface vehicle's brain (DESIGN.md, "Processes"). A thin shell: the work is
// in shoal_rosv_agent_lib (the core) and shoal_rosv_agent_process (the DDS shell).
//
//   shoal-rosv --scenario FILE [--set KEY=VALUE ... --domain N --run-dir DIR --name NAME]
//                                                the agent itself, in lockstep (rosv_process.hpp)
#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <chrono>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "shoal/common/logging.hpp"
#include "shoal/common/process_options.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/common/yaml_reader.hpp"
#include "shoal/rosv/rosv_process.hpp"

int main(int argc, char** argv) {
  CLI::App app{"shoal-rosv: the surface vehicle (ROSV) of a shoal swarm"};
  shoal::ProcessOptions process;
  std::filesystem::path scenario_file;
  std::vector<std::string> overrides;
  app.add_option("--scenario", scenario_file, "scenario YAML file");
  app.add_option("--set", overrides, "override a scenario value by its dotted key");
  shoal::add_process_options(app, process, "rosv");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);  // prints help, version or the error
    return code == 0 ? 0 : shoal::rosv::kExitInvalidInput;
  }

  // A bad scenario is refused before anything starts (exit 2).
  shoal::Scenario scenario;
  try {
    if (scenario_file.empty()) throw CLI::RequiredError("--scenario");
    scenario = shoal::load_scenario(scenario_file, overrides);
  } catch (const CLI::Error& error) {
    std::cerr << "shoal-rosv: " << error.what() << '\n';
    return shoal::rosv::kExitInvalidInput;
  } catch (const shoal::ConfigError& error) {
    std::cerr << "shoal-rosv: " << error.what() << '\n';
    return shoal::rosv::kExitInvalidInput;
  }
  shoal::rosv::RosvProcessOptions run;
  run.domain_id = process.domain_id;
  run.name = process.name;
  run.watchdog = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(process.watchdog_s));
  shoal::init_logging(run.name, process.run_dir);
  try {
    shoal::rosv::run_rosv_process(scenario, run);
    return 0;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
}
