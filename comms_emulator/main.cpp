// shoal-comms: the acoustic channel process (DESIGN.md, "Processes"). Parses its options,
// loads the scenario and hands over to the DDS shell around the AcousticChannel core.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <exception>
#include <filesystem>
#include <string>

#include "shoal/common/logging.hpp"
#include "shoal/common/process_options.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/comms/channel_process.hpp"

int main(int argc, char** argv) {
  CLI::App app{"shoal-comms: the acoustic channel between the ROSV and the vehicles"};
  shoal::ProcessOptions options;
  std::filesystem::path scenario_file;
  app.add_option("--scenario", scenario_file, "scenario YAML file")->required()->check(CLI::ExistingFile);
  shoal::add_process_options(app, options, "comms");
  CLI11_PARSE(app, argc, argv);
  shoal::init_logging(options.name, options.run_dir);

  try {
    const shoal::Scenario scenario = shoal::load_scenario(scenario_file);
    // The scenario's run.watchdog_s unless the command line says otherwise.
    if (app.get_option("--watchdog-s")->count() == 0) options.watchdog_s = scenario.run.watchdog_s;
    return shoal::comms::run_channel_process(scenario, options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
