#pragma once
// The DDS entities of an agent shell (shoal-vehicle, shoal-rosv), in both modes.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep_dds/admission.hpp"
#include "shoal/common/lockstep_dds/barrier.hpp"
#include "shoal/common/lockstep_dds/start_gate.hpp"

namespace shoal::lockstep {

// Every DDS entity of an agent's shell (the ROSV's with RosvSensors, a vehicle's with
// SensorFrame): its sensors and its deliveries (both in its receiver partition) in, its
// AgentOutput out; in realtime the clock too (Tick, for its wall epoch), in lockstep its
// ModemTransmission out instead. In lockstep an agent reads no Tick (its sensor sample carries
// `last`) and the channel reads no AgentOutput (only the ModemTransmissions GroundTruth names):
// a reader that is not needed would still be sent every sample.
template <class Sensor>
struct AgentLinks {
  AgentLinks(std::uint32_t domain_id, const std::string& name, ProducerId self, bool realtime)
      : participant(domain_id, name),
        tick_topic(participant),
        sensor_topic(participant),
        delivery_topic(participant),
        output_topic(participant),
        ticks(realtime ? std::optional<dds::Reader<shoal_msg_Tick>>(std::in_place, participant, tick_topic,
                                                                     dds::Qos::lockstep())
                       : std::nullopt),
        sensors(participant, sensor_topic, dds::Qos::lockstep(), receiver_partition(self)),
        deliveries(participant, delivery_topic, dds::Qos::lockstep(), receiver_partition(self)),
        outputs(participant, output_topic, dds::Qos::lockstep_writer(), producer_partition(self)),
        transmission_topic(participant),
        transmissions(realtime ? std::nullopt
                               : std::optional<dds::Writer<shoal_msg_ModemTransmission>>(
                                     std::in_place, participant, transmission_topic, dds::Qos::lockstep_writer(),
                                     producer_partition(self))),
        event_topic(participant),
        events(participant, event_topic, dds::Qos::lockstep_writer()),
        roster(participant) {}

  // Step 0: what the agent's endpoints must match before it says Ready — one writer of Tick
  // (realtime), of its sensors and of its deliveries; AgentOutput read by physics (and in
  // realtime by the channel), ModemTransmission (lockstep) by the channel, FaultEvent by physics.
  void expect(StartGate& gate) const {
    if (ticks) gate.expect(*ticks, 1);
    gate.expect(sensors, 1);
    gate.expect(deliveries, 1);
    gate.expect(outputs, ticks ? 2 : 1);
    if (transmissions) gate.expect(*transmissions, 1);
    gate.expect(events, 1);
  }

  // Step 0's end: physics and the channel bound to their participants, and only they heard for
  // the sensor samples, Tick and ModemDeliveries (lockstep_dds/admission.hpp).
  void guard_readers(std::chrono::nanoseconds timeout) {
    roster.wait_for_roles({"physics", "comms"}, timeout);
    if (ticks) guard(*ticks, roster, ledger);
    guard(sensors, roster, ledger);
    guard(deliveries, roster, ledger);
  }

  // Step 3: tick k's AgentOutput, after its frames as a ModemTransmission when there are any
  // (lockstep), so the channel has them by the time physics names the agent in GroundTruth.
  void write(const shoal_msg_AgentOutput& output) const {
    if (transmissions && output.frames._length > 0) {
      shoal_msg_ModemTransmission transmission{};
      transmission.src = output.id;
      transmission.k = output.k;
      transmission.frames = output.frames;  // points at the output's frames, owns nothing
      transmission.frames._release = false;
      transmissions->write(transmission);
    }
    outputs.write(output);
  }

  // The first sample of each reason this agent dropped since the last call, as a FaultEvent
  // that physics puts in faults.csv (lockstep_dds/barrier.hpp, drop_event).
  void publish_drops(TickIndex k, double t_s, ProducerId self) const {
    for (const Drop& drop : ledger.take_firsts_of_reason()) events.write(drop_event(drop, k, t_s, self));
  }

  dds::Participant participant;
  dds::Topic<shoal_msg_Tick> tick_topic;
  dds::Topic<Sensor> sensor_topic;
  dds::Topic<shoal_msg_ModemDeliveries> delivery_topic;
  dds::Topic<shoal_msg_AgentOutput> output_topic;
  std::optional<dds::Reader<shoal_msg_Tick>> ticks;  // realtime only
  dds::Reader<Sensor> sensors;
  dds::Reader<shoal_msg_ModemDeliveries> deliveries;
  dds::Writer<shoal_msg_AgentOutput> outputs;
  dds::Topic<shoal_msg_ModemTransmission> transmission_topic;
  std::optional<dds::Writer<shoal_msg_ModemTransmission>> transmissions;  // lockstep only
  dds::Topic<shoal_msg_FaultEvent> event_topic;
  dds::Writer<shoal_msg_FaultEvent> events;  // its dropped samples, for faults.csv
  Roster roster;      // who is who, from the Ready samples
  mutable DropLedger ledger;  // the samples nobody may act on (logged and counted)
};

}  // namespace shoal::lockstep
