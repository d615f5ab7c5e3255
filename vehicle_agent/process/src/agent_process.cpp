#include "shoal/vehicle/agent_process.hpp"

#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/lockstep_dds/agent_ports.hpp"
#include "shoal/common/sensor_messages.hpp"

namespace shoal::vehicle {
namespace {

using AgentLinks = lockstep::AgentLinks<shoal_msg_SensorFrame>;

void read_sensors(const shoal_msg_SensorFrame& sample, VehicleInputs& inputs) { inputs.sensors = to_frame(sample); }

}  // namespace

uint32_t run_agent_process(const Scenario& scenario, const AgentProcessOptions& options) {
  const auto id = static_cast<lockstep::ProducerId>(options.id);
  VehicleAgent agent(scenario, options.id - 1, options.agent);
  VehicleStep core(agent);
  const bool realtime = scenario.run.mode == RunMode::kRealtime;
  AgentLinks links(options.domain_id, options.name, id, realtime);

  // Step 0 (AgentLinks::expect).
  lockstep::StartGate gate(links.participant, options.name, id, "vehicle");
  links.expect(gate);
  gate.announce_ready(options.watchdog);
  links.guard_readers(options.watchdog);

  const lockstep::AgentIdentity who{.name = options.name, .self = id, .sensor_from = id};
  return lockstep::run_agent(core, links, who, read_sensors, realtime, options.watchdog, scenario.run.tick_s);
}

}  // namespace shoal::vehicle
