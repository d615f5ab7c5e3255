// shoal-vehicle: one I-AUV's brain (DESIGN.md, "Processes"). A thin shell: the work is in
// shoal_vehicle_agent_lib. Each subcommand registers here and calls one library function.
//
//   shoal-vehicle eval-potentials < input.json   the potential field's forces (eval_potentials.hpp)
//   shoal-vehicle eval-fk < input.json           end-effector pose by Table 2's DH (eval_fk.hpp)
//
//   shoal-vehicle --id i --scenario FILE [--domain N --run-dir DIR --name NAME]
//                                                the agent itself, in lockstep (agent_process.hpp)
#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <chrono>
#include <exception>
#include <filesystem>
#include <iostream>

#include "shoal/common/logging.hpp"
#include "shoal/common/process_options.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/common/yaml_reader.hpp"
#include "shoal/vehicle/agent_process.hpp"
#include "shoal/vehicle/eval_fk.hpp"
#include "shoal/vehicle/eval_potentials.hpp"

int main(int argc, char** argv) {
  CLI::App app{"shoal-vehicle: one I-AUV of a shoal swarm, and its diagnostics"};
  // No subcommand: the agent's run mode.
  app.require_subcommand(0, 1);
  shoal::ProcessOptions process;
  int id = 0;
  std::filesystem::path scenario_file;
  std::vector<std::string> overrides;
  app.add_option("--id", id, "producer id i of this vehicle, 1..vehicles.count");
  app.add_option("--scenario", scenario_file, "scenario YAML file");
  app.add_option("--set", overrides, "override a scenario value by its dotted key");
  shoal::add_process_options(app, process, "");

  CLI::App* eval_potentials = app.add_subcommand(
      "eval-potentials",
      "Forces of the potential field on one vehicle: JSON {params, state} on stdin, "
      "JSON forces [N, world frame] on stdout; exit 2 on invalid input");

  CLI::App* eval_fk = app.add_subcommand(
      "eval-fk",
      "End-effector pose in the arm base frame by Table 2 (standard DH): JSON {q, lengths?} on "
      "stdin, JSON {position, rotation} on stdout; exit 2 on invalid input");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);  // prints help, version or the error
    return code == 0 ? 0 : shoal::vehicle::kExitInvalidInput;
  }

  try {
    if (*eval_potentials) return shoal::vehicle::run_eval_potentials(std::cin, std::cout, std::cerr);
    if (*eval_fk) return shoal::vehicle::run_eval_fk(std::cin, std::cout, std::cerr);
  } catch (const std::exception& error) {
    std::cerr << "shoal-vehicle: " << error.what() << '\n';
    return 1;
  }

  // The run mode: a bad scenario or id is refused before anything starts (exit 2).
  shoal::Scenario scenario;
  try {
    if (scenario_file.empty()) throw CLI::RequiredError("--scenario");
    scenario = shoal::load_scenario(scenario_file, overrides);
    if (id < 1 || id > scenario.vehicles.count) {
      throw CLI::ValidationError("--id", "must be a producer id from 1 to " + std::to_string(scenario.vehicles.count));
    }
  } catch (const CLI::Error& error) {
    std::cerr << "shoal-vehicle: " << error.what() << '\n';
    return shoal::vehicle::kExitInvalidInput;
  } catch (const shoal::ConfigError& error) {
    std::cerr << "shoal-vehicle: " << error.what() << '\n';
    return shoal::vehicle::kExitInvalidInput;
  }
  shoal::vehicle::AgentProcessOptions run;
  run.id = id;
  run.domain_id = process.domain_id;
  run.name = process.name.empty() ? "vehicle-" + std::to_string(id) : process.name;
  run.watchdog = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(process.watchdog_s));
  shoal::init_logging(run.name, process.run_dir);
  try {
    shoal::vehicle::run_agent_process(scenario, run);
    return 0;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
}
