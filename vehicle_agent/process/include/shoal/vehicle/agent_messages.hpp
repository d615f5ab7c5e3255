#pragma once
// The vehicle agent's DDS samples ↔ its core's plain structs: AgentOutput out (SensorFrame in
// through common/sensor_messages.hpp, ModemDeliveries through common/modem_messages.hpp). Only the types generated from idl/shoal.idl; no DDS entity is touched.
#include <cstdint>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/common/sensor_messages.hpp"
#include "shoal/vehicle/vehicle_agent.hpp"

namespace shoal::vehicle {

// ModemDeliveries in: the conversion every agent shares.
using comms::to_deliveries;

// An AgentOutput sample whose sequences point into storage this object owns: keep it alive
// until the sample is written.
class AgentOutputMessage {
 public:
  AgentOutputMessage(uint16_t id, lockstep::TickIndex k, const VehicleOutputs& out);
  AgentOutputMessage(const AgentOutputMessage&) = delete;
  AgentOutputMessage& operator=(const AgentOutputMessage&) = delete;
  const shoal_msg_AgentOutput& sample() const { return sample_; }

 private:
  shoal_msg_AgentOutput sample_{};
  std::vector<double> thrusts_;
  std::vector<double> joints_;
  comms::OutgoingFrames frames_;
  std::vector<shoal_msg_PeerEstimate> peers_;
};

}  // namespace shoal::vehicle
