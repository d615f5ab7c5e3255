#include "shoal/rosv/rosv_process.hpp"

#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/lockstep_dds/agent_ports.hpp"
#include "shoal/common/sensor_messages.hpp"

namespace shoal::rosv {
namespace {

using RosvLinks = lockstep::AgentLinks<shoal_msg_RosvSensors>;

void read_sensors(const shoal_msg_RosvSensors& sample, RosvInputs& inputs) {
  inputs.sensors = to_frame(sample);
  inputs.usbl_target = sample.usbl_target;
}

}  // namespace

uint32_t run_rosv_process(const Scenario& scenario, const RosvProcessOptions& options) {
  RosvAgent agent(scenario, options.codec);
  RosvStep core(agent, scenario.run.tick_s);
  const bool realtime = scenario.run.mode == RunMode::kRealtime;
  RosvLinks links(options.domain_id, options.name, lockstep::ProducerId{0}, realtime);

  // Step 0 (AgentLinks::expect).
  lockstep::StartGate gate(links.participant, options.name, kRosvNodeId, "rosv");
  links.expect(gate);
  gate.announce_ready(options.watchdog);
  links.guard_readers(options.watchdog);

  // RosvSensors has one producer (physics, 0), and ModemDeliveries{dst 0} is the ROSV's.
  const lockstep::AgentIdentity who{.name = options.name, .self = kRosvNodeId, .sensor_from = 0};
  return lockstep::run_agent(core, links, who, read_sensors, realtime, options.watchdog, scenario.run.tick_s);
}

}  // namespace shoal::rosv
