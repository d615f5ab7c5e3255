#pragma once
// The DDS ports of an agent (common/runner.hpp): the ROSV's over RosvSensors, a vehicle's over
// SensorFrame, one pair for both. In, ModemDeliveries{self} and the sensor sample of a tick; out,
// its AgentOutput (and ModemTransmission in lockstep, AgentLinks::write).
#include <spdlog/spdlog.h>

#include <chrono>
#include <string>
#include <utility>

#include "shoal/common/agent_output_messages.hpp"
#include "shoal/common/lockstep_dds/agent_links.hpp"
#include "shoal/common/lockstep_dds/barrier.hpp"
#include "shoal/common/lockstep_dds/realtime.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/common/runner.hpp"

namespace shoal::lockstep {

// Who an agent is on the wire.
struct AgentIdentity {
  std::string name;            // "v0", "rosv", for the log
  ProducerId self = 0;         // its producer id, and its receiver partition
  ProducerId sensor_from = 0;  // the producer id its sensor samples carry (SensorFrame.vehicle, 0 for RosvSensors)
};

// The core's sensor inputs from one sensor sample (deliveries apart).
template <class Sensor, class Inputs>
using ReadSensors = void (*)(const Sensor& sample, Inputs& inputs);

// What both modes share: who the agent is, how its sensors are read, how its output goes out.
template <class Sensor, class Inputs>
class AgentPort : public Port<Inputs, AgentOutputFrame> {
 public:
  bool ready(TickIndex) const override { return true; }

  // Tick k's dropped samples (the first of each reason) go out before its AgentOutput, so
  // physics has them when it records tick k.
  void send(TickIndex k, AgentOutputFrame output) override {
    links_.publish_drops(k, static_cast<double>(k) * tick_s_, who_.self);
    const AgentOutputSample message(k, output);
    links_.write(message.sample());
  }

 protected:
  AgentPort(const AgentLinks<Sensor>& links, AgentIdentity who, ReadSensors<Sensor, Inputs> read, double tick_s)
      : links_(links), who_(std::move(who)), read_(read), tick_s_(tick_s) {}

  const AgentLinks<Sensor>& links_;
  const AgentIdentity who_;
  const ReadSensors<Sensor, Inputs> read_;
  const double tick_s_;  // run.tick_s, for the time of a FaultEvent
};

// Lockstep: ModemDeliveries{self, k}, then the sensor sample of tick k, each at its barrier.
// Physics and the channel are infrastructure, not producers in the live set: waiting for them
// needs no exit monitor; the watchdog ends a wait on a dead one.
template <class Sensor, class Inputs>
class AgentLockstepPort final : public AgentPort<Sensor, Inputs> {
 public:
  AgentLockstepPort(const AgentLinks<Sensor>& links, AgentIdentity who, ReadSensors<Sensor, Inputs> read,
                    std::chrono::nanoseconds watchdog, double tick_s)
      : AgentPort<Sensor, Inputs>(links, std::move(who), read, tick_s),
        self_{this->who_.self},
        sensor_from_{this->who_.sensor_from},
        sensors_(links.participant, links.sensors, nullptr,
                 {.what = dds::TopicTraits<Sensor>::name, .watchdog = watchdog, .ledger = &links.ledger,
                  .source = "physics"}),
        deliveries_(links.participant, links.deliveries, nullptr,
                    {.what = "ModemDeliveries", .watchdog = watchdog, .ledger = &links.ledger, .source = "comms"}) {}

  std::optional<Received<Inputs>> receive(TickIndex k) override {
    Received<Inputs> received;
    received.k = k;
    // ModemDeliveries{k} first: the channel sends it once it has tick k's GroundTruth, which
    // physics sends before the sensors, so it is almost always the last to arrive, and waiting
    // for it first wakes this thread once per tick, not twice.
    received.inputs.deliveries = comms::to_deliveries(*deliveries_.wait(k, self_).samples.front());
    const auto sensors = sensors_.wait(k, sensor_from_);
    const Sensor& sample = *sensors.samples.front();
    this->read_(sample, received.inputs);
    received.last = sample.last;
    return received;
  }

 private:
  const LiveSet self_;
  const LiveSet sensor_from_;
  Barrier<Sensor> sensors_;
  Barrier<shoal_msg_ModemDeliveries> deliveries_;
};

// Realtime (DESIGN.md, "Modes"): the newest tick whose Tick and sensor sample are in, with
// whatever deliveries have arrived; ticks overtaken meanwhile are skipped (and counted).
template <class Sensor, class Inputs>
class AgentRealtimePort final : public AgentPort<Sensor, Inputs> {
 public:
  AgentRealtimePort(const AgentLinks<Sensor>& links, AgentIdentity who, ReadSensors<Sensor, Inputs> read,
                    std::chrono::nanoseconds watchdog, double tick_s)
      : AgentPort<Sensor, Inputs>(links, std::move(who), read, tick_s),
        follower_(links.participant, *links.ticks, links.sensors, this->who_.sensor_from, watchdog) {}

  std::optional<Received<Inputs>> receive(TickIndex) override {
    auto step = follower_.next();
    if (step.skipped > 0) {
      spdlog::debug("{}: {} tick(s) skipped before tick {}", this->who_.name, step.skipped, step.k);
    }
    Received<Inputs> received;
    received.k = step.k;
    received.last = step.last;
    this->read_(*step.sensors, received.inputs);
    for (const auto& sample : take_of(this->links_.deliveries, this->who_.self)) {
      const auto deliveries = comms::to_deliveries(*sample);
      received.inputs.deliveries.insert(received.inputs.deliveries.end(), deliveries.begin(), deliveries.end());
    }
    return received;
  }

  // Ticks skipped so far.
  std::uint64_t skipped() const { return follower_.skipped(); }

 private:
  RealtimeFollower<Sensor> follower_;
};

// Runs an agent's core to the last tick over DDS in the scenario's mode (after the start gate);
// returns one past the last tick stepped. tick_s: run.tick_s.
template <class Core, class Sensor>
TickIndex run_agent(Core& core, const AgentLinks<Sensor>& links, const AgentIdentity& who,
                    ReadSensors<Sensor, typename Core::InputType> read, bool realtime,
                    std::chrono::nanoseconds watchdog, double tick_s) {
  using Inputs = typename Core::InputType;
  if (realtime) {
    AgentRealtimePort<Sensor, Inputs> port(links, who, read, watchdog, tick_s);
    const TickIndex ticks = Runner<Core>(who.name, core, port).run();
    spdlog::info("{}: last tick {} done (realtime: {} tick(s) skipped); samples dropped: {}", who.name, ticks - 1,
                 port.skipped(), links.ledger.summary());
    return ticks;
  }
  AgentLockstepPort<Sensor, Inputs> port(links, who, read, watchdog, tick_s);
  const TickIndex ticks = Runner<Core>(who.name, core, port).run();
  spdlog::info("{}: last tick {} done; samples dropped: {}", who.name, ticks - 1, links.ledger.summary());
  return ticks;
}

}  // namespace shoal::lockstep
