// shoal: the user's entry point (deploy/shoal hands over to it after set-up). Each subcommand
// lives in deploy/src/<name>_command.cpp; add one by registering it here.
#include <vector>

#include "shoal/deploy/commands.hpp"
#include "shoal/deploy/process_exit_publisher.hpp"

int main(int argc, char** argv) {
  namespace deploy = shoal::deploy;
  CLI::App app{"shoal: launch, inspect and tear down a swarm of shoal processes"};
  const std::vector<deploy::Subcommand> subcommands{
      deploy::add_up_command(app, {deploy::process_exit_publisher_factory()}),
      deploy::add_down_command(app),
      deploy::add_ps_command(app),
      deploy::add_logs_command(app),
      deploy::add_compose_command(app),
      deploy::add_validate_command(app),
      deploy::add_fault_command(app),
      deploy::add_run_command(app, {deploy::process_exit_publisher_factory()}),
      deploy::add_report_command(app),
      deploy::add_demo_command(app, {deploy::process_exit_publisher_factory()}),
      deploy::add_tune_command(app),
      deploy::add_sweep_command(app),
      deploy::add_experiment_command(app),
      deploy::add_topics_command(app),
      deploy::add_export_command(app),
  };
  return deploy::run_cli(app, subcommands, argc, argv);
}
