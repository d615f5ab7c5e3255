#include "shoal/vehicle/agent_process.hpp"

#include <spdlog/spdlog.h>

#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/agent_output_messages.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/common/sensor_messages.hpp"

namespace shoal::vehicle {
namespace {

using AgentLinks = lockstep::AgentLinks<shoal_msg_SensorFrame>;

uint32_t run_lockstep(VehicleAgent& agent, const AgentLinks& links, lockstep::ProducerId id,
                      const AgentProcessOptions& options) {
  // Physics and the channel are infrastructure, not producers in the live set: waiting for
  // them needs no exit monitor; the watchdog ends a wait on a dead one.
  lockstep::Barrier<shoal_msg_SensorFrame> sensor_barrier(links.participant, links.sensors, nullptr,
                                                          {"SensorFrame", options.watchdog});
  lockstep::Barrier<shoal_msg_ModemDeliveries> delivery_barrier(links.participant, links.deliveries, nullptr,
                                                                {"ModemDeliveries", options.watchdog});
  const lockstep::LiveSet self{id};
  for (lockstep::TickIndex k = 0;; ++k) {
    // ModemDeliveries{k} first: the channel sends it once it has tick k's GroundTruth, which
    // physics sends before the SensorFrames, so it is almost always the last to arrive, and
    // waiting for it first wakes this thread once per tick, not twice.
    VehicleInputs inputs;
    inputs.deliveries = comms::to_deliveries(*delivery_barrier.wait(k, self).samples.front());
    const auto sensors = sensor_barrier.wait(k, self);
    const shoal_msg_SensorFrame& frame = *sensors.samples.front();
    inputs.sensors = to_frame(frame);
    const VehicleOutputs out = agent.step(k, inputs);
    const AgentOutputSample message(k, agent_output(id, out));
    links.write(message.sample());
    if (frame.last) {
      spdlog::info("{}: last tick {} done", options.name, k);
      return k + 1;
    }
  }
}

// Realtime (DESIGN.md, "Modes"): on each SensorFrame, with whatever deliveries have arrived.
uint32_t run_realtime(VehicleAgent& agent, const AgentLinks& links, lockstep::ProducerId id,
                      const AgentProcessOptions& options) {
  lockstep::RealtimeFollower<shoal_msg_SensorFrame> follower(links.participant, *links.ticks, links.sensors, id,
                                                             options.watchdog);
  for (;;) {
    auto step = follower.next();
    if (step.skipped > 0) spdlog::debug("{}: {} tick(s) skipped before tick {}", options.name, step.skipped, step.k);
    VehicleInputs inputs;
    inputs.sensors = to_frame(*step.sensors);
    for (const auto& sample : lockstep::take_of(links.deliveries, id)) {
      const auto deliveries = comms::to_deliveries(*sample);
      inputs.deliveries.insert(inputs.deliveries.end(), deliveries.begin(), deliveries.end());
    }
    const VehicleOutputs out = agent.step(step.k, inputs);
    const AgentOutputSample message(step.k, agent_output(id, out));
    links.write(message.sample());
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
  const bool realtime = scenario.run.mode == RunMode::kRealtime;
  const AgentLinks links(options.domain_id, options.name, id, realtime);

  // Step 0 (AgentLinks::expect).
  lockstep::StartGate gate(links.participant, options.name, id, "vehicle");
  links.expect(gate);
  gate.announce_ready(options.watchdog);

  return realtime ? run_realtime(agent, links, id, options) : run_lockstep(agent, links, id, options);
}

}  // namespace shoal::vehicle
