#include "shoal/vehicle/agent_process.hpp"

#include <spdlog/spdlog.h>

#include "shoal/common/lockstep_dds.hpp"
#include "shoal/vehicle/agent_messages.hpp"

namespace shoal::vehicle {

uint32_t run_agent_process(const Scenario& scenario, const AgentProcessOptions& options) {
  const auto id = static_cast<lockstep::ProducerId>(options.id);
  VehicleAgent agent(scenario, options.id - 1, options.agent);

  dds::Participant participant(options.domain_id);
  dds::Topic<shoal_msg_Tick> tick_topic(participant);
  dds::Topic<shoal_msg_SensorFrame> sensor_topic(participant);
  dds::Topic<shoal_msg_ModemDeliveries> delivery_topic(participant);
  dds::Topic<shoal_msg_AgentOutput> output_topic(participant);
  dds::Reader<shoal_msg_Tick> ticks(participant, tick_topic, dds::Qos::lockstep());
  dds::Reader<shoal_msg_SensorFrame> sensors(participant, sensor_topic, dds::Qos::lockstep());
  dds::Reader<shoal_msg_ModemDeliveries> deliveries(participant, delivery_topic, dds::Qos::lockstep());
  dds::Writer<shoal_msg_AgentOutput> outputs(participant, output_topic, dds::Qos::lockstep());

  // Physics and the channel are infrastructure, not producers in the live set: waiting for
  // them needs no exit monitor; the watchdog ends a wait on a dead one.
  lockstep::Barrier<shoal_msg_Tick> tick_barrier(participant, ticks, nullptr, {"Tick", options.watchdog});
  lockstep::Barrier<shoal_msg_SensorFrame> sensor_barrier(participant, sensors, nullptr, {"SensorFrame", options.watchdog});
  lockstep::Barrier<shoal_msg_ModemDeliveries> delivery_barrier(participant, deliveries, nullptr,
                                                                {"ModemDeliveries", options.watchdog});

  // Step 0: Tick, SensorFrame and ModemDeliveries each have one writer (physics, physics, the
  // channel); AgentOutput has two readers (physics and the channel).
  lockstep::StartGate gate(participant, options.name, id, "vehicle");
  gate.expect(ticks, 1);
  gate.expect(sensors, 1);
  gate.expect(deliveries, 1);
  gate.expect(outputs, 2);
  gate.announce_ready(options.watchdog);

  const lockstep::LiveSet self{id};
  for (lockstep::TickIndex k = 0;; ++k) {
    const auto tick = tick_barrier.wait(k, lockstep::LiveSet{0});
    VehicleInputs inputs;
    inputs.sensors = to_sensors(*sensor_barrier.wait(k, self).samples.front());
    inputs.deliveries = to_deliveries(*delivery_barrier.wait(k, self).samples.front());
    const VehicleOutputs out = agent.step(k, inputs);
    const AgentOutputMessage message(id, k, out);
    outputs.write(message.sample());
    if (tick.samples.front()->last) {
      spdlog::info("{}: last tick {} done", options.name, k);
      return k + 1;
    }
  }
}

}  // namespace shoal::vehicle
