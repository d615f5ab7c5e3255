// shoal-physics: the world and the clock of a shoal run (DESIGN.md, "Processes"). A thin shell:
// the work is in shoal_physics_server_lib (World, sensors, PhysicsCore) and
// shoal_physics_server_process (the DDS shell).
//
//   shoal-physics --scenario FILE [--set KEY=VALUE ...] [--peer NAME ...]
//                 [--domain N --run-dir DIR --name NAME --watchdog-s S]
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
#include "shoal/physics_server/physics_process.hpp"

namespace {
constexpr int kExitInvalidInput = 2;
}

int main(int argc, char** argv) {
  CLI::App app{"shoal-physics: the world, the clock and the run records of a shoal swarm"};
  shoal::ProcessOptions process;
  std::filesystem::path scenario_file;
  std::vector<std::string> overrides;
  std::vector<std::string> peers;
  app.add_option("--scenario", scenario_file, "scenario YAML file")->required();
  app.add_option("--set", overrides, "override a scenario value by its dotted key");
  app.add_option("--peer", peers,
                 "instance name whose Ready the start gate waits for (repeat); default: comms, rosv, v0 ... v<n-1>");
  shoal::add_process_options(app, process, "physics");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? 0 : kExitInvalidInput;
  }

  // A bad scenario is refused before anything starts (exit 2).
  shoal::Scenario scenario;
  try {
    scenario = shoal::load_scenario(scenario_file, overrides);
  } catch (const shoal::ConfigError& error) {
    std::cerr << "shoal-physics: " << error.what() << '\n';
    return kExitInvalidInput;
  }
  shoal::physics::PhysicsProcessOptions run;
  run.domain_id = process.domain_id;
  run.name = process.name;
  run.run_dir = process.run_dir;
  run.peers = peers;
  run.watchdog = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(process.watchdog_s));
  shoal::init_logging(run.name, process.run_dir);
  try {
    shoal::physics::run_physics_process(scenario, run);
    return 0;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
}
