#include "shoal/rosv/rosv_process.hpp"

#include <spdlog/spdlog.h>

#include "shoal/common/lockstep_dds.hpp"
#include "shoal/rosv/rosv_messages.hpp"

namespace shoal::rosv {

uint32_t run_rosv_process(const Scenario& scenario, const RosvProcessOptions& options) {
  const lockstep::ProducerId id = kRosvNodeId;
  // The USBL tracks the reference vehicle (vehicles.reference is its index; producer id = index + 1).
  const auto reference_id = static_cast<uint16_t>(scenario.vehicles.reference + 1);
  RosvAgent agent(scenario, options.codec);

  dds::Participant participant(options.domain_id);
  dds::Topic<shoal_msg_Tick> tick_topic(participant);
  dds::Topic<shoal_msg_RosvSensors> sensor_topic(participant);
  dds::Topic<shoal_msg_ModemDeliveries> delivery_topic(participant);
  dds::Topic<shoal_msg_AgentOutput> output_topic(participant);
  dds::Reader<shoal_msg_Tick> ticks(participant, tick_topic, dds::Qos::lockstep());
  dds::Reader<shoal_msg_RosvSensors> sensors(participant, sensor_topic, dds::Qos::lockstep());
  dds::Reader<shoal_msg_ModemDeliveries> deliveries(participant, delivery_topic, dds::Qos::lockstep());
  dds::Writer<shoal_msg_AgentOutput> outputs(participant, output_topic, dds::Qos::lockstep());

  // Physics and the channel are infrastructure, not producers in the live set: waiting for
  // them needs no exit monitor; the watchdog ends a wait on a dead one. RosvSensors has one
  // producer (physics, 0), and ModemDeliveries{dst 0} is the ROSV's.
  lockstep::Barrier<shoal_msg_Tick> tick_barrier(participant, ticks, nullptr, {"Tick", options.watchdog});
  lockstep::Barrier<shoal_msg_RosvSensors> sensor_barrier(participant, sensors, nullptr,
                                                          {"RosvSensors", options.watchdog});
  lockstep::Barrier<shoal_msg_ModemDeliveries> delivery_barrier(participant, deliveries, nullptr,
                                                                {"ModemDeliveries", options.watchdog});

  // Step 0: Tick, RosvSensors and ModemDeliveries each have one writer (physics, physics, the
  // channel); AgentOutput has two readers (physics and the channel).
  lockstep::StartGate gate(participant, options.name, id, "rosv");
  gate.expect(ticks, 1);
  gate.expect(sensors, 1);
  gate.expect(deliveries, 1);
  gate.expect(outputs, 2);
  gate.announce_ready(options.watchdog);

  const lockstep::LiveSet physics{0};
  const lockstep::LiveSet self{id};
  bool warned_usbl_target = false;
  for (lockstep::TickIndex k = 0;; ++k) {
    const auto tick = tick_barrier.wait(k, physics);
    const auto sensor_result = sensor_barrier.wait(k, physics);
    const shoal_msg_RosvSensors& sample = *sensor_result.samples.front();
    RosvInputs inputs;
    inputs.sensors = to_sensor_sample(sample);
    // A fix of another vehicle is not one of the reference: refused as if it had dropped out.
    if (sample.usbl_fresh && sample.usbl_target != reference_id) {
      inputs.sensors.usbl_fresh = false;
      if (!warned_usbl_target) {
        spdlog::warn("tick {}: USBL fix of producer {} refused: the reference vehicle is producer {}", k,
                     sample.usbl_target, reference_id);
        warned_usbl_target = true;
      }
    }
    inputs.deliveries = comms::to_deliveries(*delivery_barrier.wait(k, self).samples.front());
    const RosvOutputs out = agent.step(k, inputs);
    const RosvOutputMessage message(k, k * scenario.run.tick_s, out);
    outputs.write(message.sample());
    if (tick.samples.front()->last) {
      spdlog::info("{}: last tick {} done", options.name, k);
      return k + 1;
    }
  }
}

}  // namespace shoal::rosv
