#include "shoal/rosv/rosv_process.hpp"

#include <spdlog/spdlog.h>

#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/agent_output_messages.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/common/sensor_messages.hpp"

namespace shoal::rosv {
namespace {

using RosvLinks = lockstep::AgentLinks<shoal_msg_RosvSensors>;

// The ROSV core's sensor inputs of one tick. A fix of another vehicle is not one of the
// reference: refused as if it had dropped out (warned once).
class SensorInput {
 public:
  explicit SensorInput(const Scenario& scenario)
      // The USBL tracks the reference vehicle (vehicles.reference is its index; producer id = index + 1).
      : reference_id_(static_cast<uint16_t>(scenario.vehicles.reference + 1)) {}

  RosvSensorFrame operator()(lockstep::TickIndex k, const shoal_msg_RosvSensors& sample) {
    RosvSensorFrame sensors = to_frame(sample);
    if (sample.usbl_fresh && sample.usbl_target != reference_id_) {
      sensors.usbl_fresh = false;
      if (!warned_usbl_target_) {
        spdlog::warn("tick {}: USBL fix of producer {} refused: the reference vehicle is producer {}", k,
                     sample.usbl_target, reference_id_);
        warned_usbl_target_ = true;
      }
    }
    return sensors;
  }

 private:
  uint16_t reference_id_;
  bool warned_usbl_target_ = false;
};

uint32_t run_lockstep(RosvAgent& agent, const RosvLinks& links, const Scenario& scenario,
                      const RosvProcessOptions& options) {
  // Physics and the channel are infrastructure, not producers in the live set: waiting for
  // them needs no exit monitor; the watchdog ends a wait on a dead one. RosvSensors has one
  // producer (physics, 0), and ModemDeliveries{dst 0} is the ROSV's.
  lockstep::Barrier<shoal_msg_RosvSensors> sensor_barrier(links.participant, links.sensors, nullptr,
                                                          {"RosvSensors", options.watchdog});
  lockstep::Barrier<shoal_msg_ModemDeliveries> delivery_barrier(links.participant, links.deliveries, nullptr,
                                                                {"ModemDeliveries", options.watchdog});
  const lockstep::LiveSet physics{0};
  const lockstep::LiveSet self{kRosvNodeId};
  SensorInput sensor_input(scenario);
  for (lockstep::TickIndex k = 0;; ++k) {
    // ModemDeliveries{k} first, as in the vehicle agent: almost always the last to arrive.
    RosvInputs inputs;
    inputs.deliveries = comms::to_deliveries(*delivery_barrier.wait(k, self).samples.front());
    const auto sensor_result = sensor_barrier.wait(k, physics);
    const shoal_msg_RosvSensors& sensors = *sensor_result.samples.front();
    inputs.sensors = sensor_input(k, sensors);
    const RosvOutputs out = agent.step(k, inputs);
    const AgentOutputSample message(k, agent_output(k * scenario.run.tick_s, out));
    links.write(message.sample());
    if (sensors.last) {
      spdlog::info("{}: last tick {} done", options.name, k);
      return k + 1;
    }
  }
}

// Realtime (DESIGN.md, "Modes"): on each RosvSensors, with whatever deliveries have arrived.
uint32_t run_realtime(RosvAgent& agent, const RosvLinks& links, const Scenario& scenario,
                      const RosvProcessOptions& options) {
  lockstep::RealtimeFollower<shoal_msg_RosvSensors> follower(links.participant, *links.ticks, links.sensors,
                                                             lockstep::ProducerId{0}, options.watchdog);
  SensorInput sensor_input(scenario);
  for (;;) {
    auto step = follower.next();
    if (step.skipped > 0) spdlog::debug("{}: {} tick(s) skipped before tick {}", options.name, step.skipped, step.k);
    RosvInputs inputs;
    inputs.sensors = sensor_input(step.k, *step.sensors);
    for (const auto& sample : lockstep::take_of(links.deliveries, kRosvNodeId)) {
      const auto deliveries = comms::to_deliveries(*sample);
      inputs.deliveries.insert(inputs.deliveries.end(), deliveries.begin(), deliveries.end());
    }
    const RosvOutputs out = agent.step(step.k, inputs);
    const AgentOutputSample message(step.k, agent_output(step.k * scenario.run.tick_s, out));
    links.write(message.sample());
    if (step.last) {
      spdlog::info("{}: last tick {} done (realtime: {} tick(s) skipped)", options.name, step.k, follower.skipped());
      return step.k + 1;
    }
  }
}

}  // namespace

uint32_t run_rosv_process(const Scenario& scenario, const RosvProcessOptions& options) {
  RosvAgent agent(scenario, options.codec);
  const bool realtime = scenario.run.mode == RunMode::kRealtime;
  const RosvLinks links(options.domain_id, options.name, lockstep::ProducerId{0}, realtime);

  // Step 0 (AgentLinks::expect).
  lockstep::StartGate gate(links.participant, options.name, kRosvNodeId, "rosv");
  links.expect(gate);
  gate.announce_ready(options.watchdog);

  return realtime ? run_realtime(agent, links, scenario, options) : run_lockstep(agent, links, scenario, options);
}

}  // namespace shoal::rosv
