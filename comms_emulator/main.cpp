// shoal-comms: the acoustic channel process (DESIGN.md, "Processes"). A thin shell: the work is
// in the AcousticChannel core and its DDS shell (channel_process.hpp).
//
//   shoal-comms --scenario FILE [--set KEY=VALUE ...] [--domain N --run-dir DIR --name NAME
//               --watchdog-s S]
#include "shoal/comms/channel_process.hpp"
#include "shoal/common/process_main.hpp"

int main(int argc, char** argv) {
  const shoal::ProcessMainSpec spec{.program = "shoal-comms",
                                    .description = "the acoustic channel between the ROSV and the vehicles",
                                    .default_name = "comms"};
  return shoal::process_main(argc, argv, spec, [](const shoal::ProcessContext& c) {
    return shoal::comms::run_channel_process(c.scenario, c.process);
  });
}
