#include "shoal/vehicle/agent_process.hpp"

#include <spdlog/spdlog.h>

#include "shoal/common/lockstep_dds.hpp"
#include "shoal/vehicle/agent_messages.hpp"

namespace shoal::vehicle {
namespace {

using AgentLinks = lockstep::AgentLinks<shoal_msg_SensorFrame>;

uint32_t run_lockstep(VehicleAgent& agent, const AgentLinks& links, lockstep::ProducerId id,
                      const AgentProcessOptions& options) {
  // Physics and the channel are infrastructure, not producers in the live set: waiting for
  // them needs no exit monitor; the watchdog ends a wait on a dead one.
  lockstep::Barrier<shoal_msg_Tick> tick_barrier(links.participant, links.ticks, nullptr, {"Tick", options.watchdog});
  lockstep::Barrier<shoal_msg_SensorFrame> sensor_barrier(links.participant, links.sensors, nullptr,
                                                          {"SensorFrame", options.watchdog});
  lockstep::Barrier<shoal_msg_ModemDeliveries> delivery_barrier(links.participant, links.deliveries, nullptr,
                                                                {"ModemDeliveries", options.watchdog});
  const lockstep::LiveSet self{id};
  for (lockstep::TickIndex k = 0;; ++k) {
    const auto tick = tick_barrier.wait(k, lockstep::LiveSet{0});
    VehicleInputs inputs;
    inputs.sensors = to_sensors(*sensor_barrier.wait(k, self).samples.front());
    inputs.deliveries = to_deliveries(*delivery_barrier.wait(k, self).samples.front());
    const VehicleOutputs out = agent.step(k, inputs);
    const AgentOutputMessage message(id, k, out);
    links.outputs.write(message.sample());
    if (tick.samples.front()->last) {
      spdlog::info("{}: last tick {} done", options.name, k);
      return k + 1;
    }
  }
}

// Realtime (DESIGN.md, "Modes"): on each SensorFrame, with whatever deliveries have arrived.
uint32_t run_realtime(VehicleAgent& agent, const AgentLinks& links, lockstep::ProducerId id,
                      const AgentProcessOptions& options) {
  lockstep::RealtimeFollower<shoal_msg_SensorFrame> follower(links.participant, links.ticks, links.sensors, id,
                                                             options.watchdog);
  for (;;) {
    auto step = follower.next();
    if (step.skipped > 0) spdlog::debug("{}: {} tick(s) skipped before tick {}", options.name, step.skipped, step.k);
    VehicleInputs inputs;
    inputs.sensors = to_sensors(*step.sensors);
    for (const auto& sample : lockstep::take_of(links.deliveries, id)) {
      const auto deliveries = to_deliveries(*sample);
      inputs.deliveries.insert(inputs.deliveries.end(), deliveries.begin(), deliveries.end());
    }
    const VehicleOutputs out = agent.step(step.k, inputs);
    const AgentOutputMessage message(id, step.k, out);
    links.outputs.write(message.sample());
    if (step.last) {
      spdlog::info("{}: last tick {} done (realtime: {} tick(s) skipped)", options.name, step.k, follower.skipped());
      return step.k + 1;
    }
  }
}

}  // namespace

uint32_t run_agent_process(const Scenario& scenario, const AgentProcessOptions& options) {
  const auto id = static_cast<lockstep::ProducerId>(options.id);
  VehicleAgent agent(scenario, options.id - 1, options.agent);
  const AgentLinks links(options.domain_id);

  // Step 0: Tick, SensorFrame and ModemDeliveries each have one writer (physics, physics, the
  // channel); AgentOutput has two readers (physics and the channel).
  lockstep::StartGate gate(links.participant, options.name, id, "vehicle");
  gate.expect(links.ticks, 1);
  gate.expect(links.sensors, 1);
  gate.expect(links.deliveries, 1);
  gate.expect(links.outputs, 2);
  gate.announce_ready(options.watchdog);

  return scenario.run.mode == RunMode::kRealtime ? run_realtime(agent, links, id, options)
                                                 : run_lockstep(agent, links, id, options);
}

}  // namespace shoal::vehicle
