// shoal-rosv: the surface vehicle's brain (DESIGN.md, "Processes"). A thin shell: the work is
// in shoal_rosv_agent_lib (the core) and shoal_rosv_agent_process (the DDS shell).
//
//   shoal-rosv --scenario FILE [--set KEY=VALUE ...] [--domain N --run-dir DIR --name NAME
//              --watchdog-s S]            the agent itself, in lockstep (rosv_process.hpp)

#include "shoal/common/process_main.hpp"
#include "shoal/rosv/rosv_process.hpp"

int main(int argc, char** argv) {
  const shoal::ProcessMainSpec spec{.program = "shoal-rosv",
                                    .description = "the surface vehicle (ROSV) of a shoal swarm",
                                    .default_name = "rosv"};
  return shoal::process_main(argc, argv, spec, [](const shoal::ProcessContext& c) {
    shoal::rosv::RosvProcessOptions run;
    run.domain_id = c.process.domain_id;
    run.name = c.process.name;
    run.watchdog = c.process.watchdog();
    shoal::rosv::run_rosv_process(c.scenario, run);
    return 0;
  });
}
