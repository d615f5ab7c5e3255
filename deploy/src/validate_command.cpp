// `shoal validate SCENARIO [--set key=value]...`: loads and checks a scenario the way every
// process will, prints the resolved scenario (or nothing with --quiet), and exits 2 with the
// file, line and key of the first problem. Nothing is started. Advice on a valid scenario
// (scenario_warnings.hpp) goes to stderr, even with --quiet.
#include <iostream>

#include "shoal/common/scenario.hpp"
#include "shoal/common/scenario_warnings.hpp"
#include "shoal/deploy/commands.hpp"

namespace shoal::deploy {

struct ValidateOptions {
  std::filesystem::path scenario;
  std::vector<std::string> overrides;  // --set dotted.key=value
  bool quiet = false;
};

Subcommand add_validate_command(CLI::App& app) {
  auto options = std::make_shared<ValidateOptions>();
  CLI::App* command = app.add_subcommand("validate", "check a scenario and print it with every default resolved");
  command->add_option("scenario", options->scenario, "scenario YAML file")->required();
  command->add_option("--set", options->overrides, "override a value by its dotted key, e.g. potentials.k_o=0");
  command->add_flag("-q,--quiet", options->quiet, "print nothing when the scenario is valid");
  return {command, [options] {
            const Scenario scenario = load_scenario(options->scenario, options->overrides);
            for (const std::string& warning : scenario_warnings(scenario)) std::cerr << "shoal: warning: " << warning << std::endl;
            if (!options->quiet) std::cout << dump_scenario(scenario);
            return 0;
          }};
}

}  // namespace shoal::deploy
