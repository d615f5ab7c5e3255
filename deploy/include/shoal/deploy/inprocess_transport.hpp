#pragma once
// The in-process transport (common/runner.hpp): what the DDS topics carry between the processes,
// held in memory for one tick at a time, and one port per core over it. A port is ready when
// everything its core needs for the tick has been sent, exactly what the DDS barrier waits for:
//   physics step k    every live agent's AgentOutput{k − 1} (none at k = 0), and the channel's
//                     fault events so far
//   channel step k    the state at t_k (GroundTruth{k}) and the frames of AgentOutput{k − 1}
//   agent step k      its sensors of t_k and its ModemDeliveries{k}
// Nothing is lost or reordered and nobody exits, so the live set is every producer.
#include <cstddef>
#include <map>
#include <optional>
#include <vector>

#include "shoal/common/agent_output.hpp"
#include "shoal/common/runner.hpp"
#include "shoal/comms/acoustic_channel.hpp"
#include "shoal/physics_server/physics_step.hpp"
#include "shoal/rosv/rosv_agent.hpp"
#include "shoal/vehicle/vehicle_agent.hpp"

namespace shoal::deploy {

// What is in flight: the state of the tick physics last began, the channel's deliveries of that
// tick, the agents' outputs by tick, the channel's fault events not yet recorded.
class InprocessBus {
 public:
  // producers: the ROSV (0) and every vehicle (1..n)
  explicit InprocessBus(std::size_t producers) : producers_(producers) {}

  class PhysicsPort;
  class ChannelPort;
  class RosvPort;
  class VehiclePort;

 private:
  struct TickOutputs {
    std::vector<std::optional<AgentOutputFrame>> by_producer;  // physics takes them
    std::vector<std::optional<std::vector<comms::ModemFrame>>> frames;  // the channel takes them
    std::size_t count = 0;
  };
  TickOutputs& outputs_of(lockstep::TickIndex k);
  // Whether every producer has sent its AgentOutput{k}.
  bool outputs_complete(lockstep::TickIndex k) const;
  void put_output(lockstep::TickIndex k, AgentOutputFrame output);
  // The agent's sensors and deliveries are in for tick k.
  bool agent_ready(lockstep::TickIndex k, lockstep::ProducerId id) const;
  std::vector<comms::Delivery> take_deliveries(lockstep::ProducerId id);

  std::size_t producers_;
  const physics::TickSnapshot* state_ = nullptr;  // in the physics core: valid until its next step
  std::optional<lockstep::TickIndex> deliveries_k_;
  std::vector<std::optional<std::vector<comms::Delivery>>> deliveries_;  // by node
  std::map<lockstep::TickIndex, TickOutputs> outputs_;
  std::vector<physics::ChannelFault> channel_faults_;
};

class InprocessBus::PhysicsPort final : public lockstep::Port<physics::PhysicsInputs, physics::PhysicsOutputs> {
 public:
  // live: every producer; last_step: PhysicsStep::last_step()
  PhysicsPort(InprocessBus& bus, lockstep::LiveSet live, lockstep::TickIndex last_step)
      : bus_(bus), live_(std::move(live)), last_step_(last_step) {}
  bool ready(lockstep::TickIndex next) const override;
  std::optional<lockstep::Received<physics::PhysicsInputs>> receive(lockstep::TickIndex next) override;
  void send(lockstep::TickIndex k, physics::PhysicsOutputs state) override;

 private:
  InprocessBus& bus_;
  lockstep::LiveSet live_;
  lockstep::TickIndex last_step_;
};

class InprocessBus::ChannelPort final : public lockstep::Port<comms::ChannelInputs, comms::ChannelOutputs> {
 public:
  explicit ChannelPort(InprocessBus& bus) : bus_(bus) {}
  bool ready(lockstep::TickIndex k) const override;
  std::optional<lockstep::Received<comms::ChannelInputs>> receive(lockstep::TickIndex k) override;
  void send(lockstep::TickIndex k, comms::ChannelOutputs out) override;

 private:
  InprocessBus& bus_;
};

class InprocessBus::RosvPort final : public lockstep::Port<rosv::RosvInputs, AgentOutputFrame> {
 public:
  explicit RosvPort(InprocessBus& bus) : bus_(bus) {}
  bool ready(lockstep::TickIndex k) const override { return bus_.agent_ready(k, rosv::kRosvNodeId); }
  std::optional<lockstep::Received<rosv::RosvInputs>> receive(lockstep::TickIndex k) override;
  void send(lockstep::TickIndex k, AgentOutputFrame output) override { bus_.put_output(k, std::move(output)); }

 private:
  InprocessBus& bus_;
};

class InprocessBus::VehiclePort final : public lockstep::Port<vehicle::VehicleInputs, AgentOutputFrame> {
 public:
  // index: the vehicle's (producer id index + 1)
  VehiclePort(InprocessBus& bus, int index) : bus_(bus), index_(index) {}
  bool ready(lockstep::TickIndex k) const override { return bus_.agent_ready(k, id()); }
  std::optional<lockstep::Received<vehicle::VehicleInputs>> receive(lockstep::TickIndex k) override;
  void send(lockstep::TickIndex k, AgentOutputFrame output) override { bus_.put_output(k, std::move(output)); }

 private:
  lockstep::ProducerId id() const { return static_cast<lockstep::ProducerId>(index_ + 1); }
  InprocessBus& bus_;
  int index_;
};

}  // namespace shoal::deploy
