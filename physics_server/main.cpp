// shoal-physics: the world and the clock of a shoal run (DESIGN.md, "Processes"). A thin shell:
// the work is in shoal_physics_server_lib (World, sensors, PhysicsCore) and
// shoal_physics_server_process (the DDS shell).
//
//   shoal-physics --scenario FILE [--set KEY=VALUE ...] [--peer NAME ...]
//                 [--domain N --run-dir DIR --name NAME --watchdog-s S]
#include <string>
#include <vector>

#include "shoal/common/process_main.hpp"
#include "shoal/physics_server/physics_process.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> peers;
  const shoal::ProcessMainSpec spec{
      .program = "shoal-physics",
      .description = "the world, the clock and the run records of a shoal swarm",
      .default_name = "physics",
      .add_options =
          [&peers](CLI::App& app) {
            app.add_option("--peer", peers,
                           "instance name whose Ready the start gate waits for (repeat); default: comms, rosv, v0 "
                           "... v<n-1>");
          }};
  return shoal::process_main(argc, argv, spec, [&peers](const shoal::ProcessContext& c) {
    shoal::physics::PhysicsProcessOptions run;
    run.domain_id = c.process.domain_id;
    run.name = c.process.name;
    run.run_dir = c.process.run_dir;
    run.peers = peers;
    run.watchdog = c.process.watchdog();
    shoal::physics::run_physics_process(c.scenario, run);
    return 0;
  });
}
