// shoal-vehicle: one I-AUV's brain (DESIGN.md, "Processes"). A thin shell: the work is in
// shoal_vehicle_agent_lib. Each subcommand registers here and calls one library function.
//
//   shoal-vehicle eval-potentials < input.json   the potential field's forces (eval_potentials.hpp)
//   shoal-vehicle eval-fk < input.json           end-effector pose by Table 2's DH (eval_fk.hpp)
//
// Still to come with issue 4, the default mode below:
//   shoal-vehicle --id i [process options]        the agent's run mode (lockstep step core)
#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "shoal/vehicle/eval_fk.hpp"
#include "shoal/vehicle/eval_potentials.hpp"

int main(int argc, char** argv) {
  CLI::App app{"shoal-vehicle: one I-AUV of a shoal swarm, and its diagnostics"};
  // Until the run mode exists, a subcommand is required.
  app.require_subcommand(1);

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
  return 1;  // unreachable: require_subcommand(1)
}
