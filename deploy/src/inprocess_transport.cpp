#include "shoal/deploy/inprocess_transport.hpp"

#include <string>
#include <utility>

namespace shoal::deploy {

using lockstep::ProducerId;
using lockstep::TickIndex;

InprocessBus::TickOutputs& InprocessBus::outputs_of(TickIndex k) {
  auto [it, inserted] = outputs_.try_emplace(k);
  if (inserted) {
    it->second.by_producer.resize(producers_);
    it->second.frames.resize(producers_);
  }
  return it->second;
}

bool InprocessBus::outputs_complete(TickIndex k) const {
  const auto it = outputs_.find(k);
  return it != outputs_.end() && it->second.count == producers_;
}

void InprocessBus::put_output(TickIndex k, AgentOutputFrame output) {
  TickOutputs& tick = outputs_of(k);
  const ProducerId id = output.id;
  tick.frames.at(id) = output.frames;
  tick.by_producer.at(id) = std::move(output);
  ++tick.count;
}

bool InprocessBus::agent_ready(TickIndex k, ProducerId id) const {
  return state_ != nullptr && state_->k == k && deliveries_k_ == k && deliveries_.at(id).has_value();
}

std::vector<comms::Delivery> InprocessBus::take_deliveries(ProducerId id) {
  std::vector<comms::Delivery> deliveries = std::move(*deliveries_.at(id));
  deliveries_.at(id).reset();
  return deliveries;
}

// ---- physics -------------------------------------------------------------------------------

bool InprocessBus::PhysicsPort::ready(TickIndex next) const { return next == 0 || bus_.outputs_complete(next - 1); }

std::optional<lockstep::Received<physics::PhysicsInputs>> InprocessBus::PhysicsPort::receive(TickIndex next) {
  lockstep::Received<physics::PhysicsInputs> received{.k = next, .last = next == last_step_, .inputs = {}};
  received.inputs.live = live_;
  if (next > 0) {
    // By producer id: the order the barrier hands them over in.
    for (std::optional<AgentOutputFrame>& output : bus_.outputs_.at(next - 1).by_producer) {
      received.inputs.outputs.push_back(std::move(*output));
    }
    // The channel took the frames of tick next − 2 in its step next − 1, before the agents' step.
    bus_.outputs_.erase(bus_.outputs_.begin(), bus_.outputs_.lower_bound(next - 1));
    received.inputs.channel_faults = std::exchange(bus_.channel_faults_, {});
  }
  return received;
}

void InprocessBus::PhysicsPort::send(TickIndex, physics::PhysicsOutputs state) { bus_.state_ = state; }

// ---- channel -------------------------------------------------------------------------------

bool InprocessBus::ChannelPort::ready(TickIndex k) const {
  return bus_.state_ != nullptr && bus_.state_->k == k && (k == 0 || bus_.outputs_.contains(k - 1));
}

std::optional<lockstep::Received<comms::ChannelInputs>> InprocessBus::ChannelPort::receive(TickIndex k) {
  const physics::TickSnapshot& state = *bus_.state_;
  lockstep::Received<comms::ChannelInputs> received{.k = k, .last = state.last, .inputs = {}};
  received.inputs.positions = comms::node_positions(state.bodies, static_cast<int>(bus_.producers_));
  if (k > 0) {
    // Every sender's frames, by producer, each in the order it sent them.
    for (std::optional<std::vector<comms::ModemFrame>>& frames : bus_.outputs_.at(k - 1).frames) {
      received.inputs.frames.insert(received.inputs.frames.end(), std::make_move_iterator(frames->begin()),
                                    std::make_move_iterator(frames->end()));
      frames.reset();
    }
  }
  return received;
}

void InprocessBus::ChannelPort::send(TickIndex k, comms::ChannelOutputs out) {
  bus_.deliveries_.assign(bus_.producers_, std::nullopt);
  for (comms::ReceiverDeliveries& deliveries : out.deliveries) {
    bus_.deliveries_.at(deliveries.dst) = std::move(deliveries.deliveries);
  }
  bus_.deliveries_k_ = k;
  for (const comms::FaultEventRecord& event : out.fault_events) {
    bus_.channel_faults_.push_back({.k = event.k,
                                    .t_s = event.t_s,
                                    .kind = std::string(to_string(event.kind)),
                                    .fault_id = static_cast<std::uint32_t>(event.fault_id),
                                    .active = event.active,
                                    .description = event.description});
  }
}

// ---- agents --------------------------------------------------------------------------------

std::optional<lockstep::Received<rosv::RosvInputs>> InprocessBus::RosvPort::receive(TickIndex k) {
  const physics::TickSnapshot& state = *bus_.state_;
  lockstep::Received<rosv::RosvInputs> received{.k = k, .last = state.last, .inputs = {}};
  received.inputs.sensors = state.rosv;
  received.inputs.usbl_target = state.usbl_target;
  received.inputs.deliveries = bus_.take_deliveries(rosv::kRosvNodeId);
  return received;
}

std::optional<lockstep::Received<vehicle::VehicleInputs>> InprocessBus::VehiclePort::receive(TickIndex k) {
  const physics::TickSnapshot& state = *bus_.state_;
  lockstep::Received<vehicle::VehicleInputs> received{.k = k, .last = state.last, .inputs = {}};
  received.inputs.sensors = state.vehicles.at(static_cast<std::size_t>(index_));
  received.inputs.deliveries = bus_.take_deliveries(id());
  return received;
}

}  // namespace shoal::deploy
