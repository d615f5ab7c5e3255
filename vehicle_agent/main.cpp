// shoal-vehicle: one I-AUV's brain (DESIGN.md, "Processes"). A thin shell: the work is in
// shoal_vehicle_agent_lib. Each subcommand registers here and calls one library function.
//
//   shoal-vehicle eval-potentials < input.json   the potential field's forces (eval_potentials.hpp)
//   shoal-vehicle eval-potentials --lines        the same for one input per line
//   shoal-vehicle eval-fk < input.json           end-effector pose by Table 2's DH (eval_fk.hpp)
//
//   shoal-vehicle --id i --scenario FILE [--set KEY=VALUE ...] [--domain N --run-dir DIR
//                 --name NAME --watchdog-s S]   the agent itself, in lockstep (agent_process.hpp)
#include <iostream>
#include <string>

#include "shoal/common/process_main.hpp"
#include "shoal/vehicle/agent_process.hpp"
#include "shoal/vehicle/eval_fk.hpp"
#include "shoal/vehicle/eval_potentials.hpp"

int main(int argc, char** argv) {
  int id = 0;
  CLI::App* eval_potentials = nullptr;
  CLI::App* eval_fk = nullptr;
  bool eval_lines = false;
  const shoal::ProcessMainSpec spec{
      .program = "shoal-vehicle",
      .description = "one I-AUV of a shoal swarm, and its diagnostics",
      .default_name = "",  // vehicle-<id>, once the id is known
      .add_options =
          [&](CLI::App& app) {
            app.require_subcommand(0, 1);  // no subcommand: the agent's run mode
            app.add_option("--id", id, "producer id i of this vehicle, 1..vehicles.count");
            eval_potentials = app.add_subcommand(
                "eval-potentials",
                "Forces of the potential field on one vehicle: JSON {params, state} on stdin, "
                "JSON forces [N, world frame] on stdout; exit 2 on invalid input");
            eval_potentials->add_flag("--lines", eval_lines,
                                      "one input per line, one output line each (many points in one process)");
            eval_fk = app.add_subcommand(
                "eval-fk",
                "End-effector pose in the arm base frame by Table 2 (standard DH): JSON {q, lengths?} on "
                "stdin, JSON {position, rotation} on stdout; exit 2 on invalid input");
          },
      .subcommand = [&]() -> std::optional<int> {
        if (*eval_potentials) {
          return eval_lines ? shoal::vehicle::run_eval_potentials_lines(std::cin, std::cout, std::cerr)
                            : shoal::vehicle::run_eval_potentials(std::cin, std::cout, std::cerr);
        }
        if (*eval_fk) return shoal::vehicle::run_eval_fk(std::cin, std::cout, std::cerr);
        return std::nullopt;
      },
      .prepare =
          [&id](shoal::ProcessContext& c) {
            if (id < 1 || id > c.scenario.vehicles.count) {
              throw CLI::ValidationError("--id", "must be a producer id from 1 to " +
                                                     std::to_string(c.scenario.vehicles.count));
            }
            if (c.process.name.empty()) c.process.name = "vehicle-" + std::to_string(id);
          }};
  return shoal::process_main(argc, argv, spec, [&id](const shoal::ProcessContext& c) {
    shoal::vehicle::AgentProcessOptions run;
    run.id = id;
    run.domain_id = c.process.domain_id;
    run.name = c.process.name;
    run.watchdog = c.process.watchdog();
    shoal::vehicle::run_agent_process(c.scenario, run);
    return 0;
  });
}
