#pragma once
// The ROSV agent's DDS samples ↔ its core's plain structs: AgentOutput out (RosvSensors in
// through common/sensor_messages.hpp, ModemDeliveries through common/modem_messages.hpp). Only the types generated from
// idl/shoal.idl; no DDS entity is touched.
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/modem_messages.hpp"
#include "shoal/common/sensor_messages.hpp"
#include "shoal/rosv/rosv_agent.hpp"

namespace shoal::rosv {

// An AgentOutput{kRosvNodeId, k} sample whose sequences point into storage this object owns:
// keep it alive until the sample is written. The ROSV has no thrusters and no arm (thrust and
// joint_velocity stay empty); its diagnostics are its own position estimate, G_d as broadcast
// and the count of rejected frames, the fields that fit (the rest stay zero).
class RosvOutputMessage {
 public:
  // @pre t_s = t_k, the time of tick k (for the age of G_d)
  RosvOutputMessage(lockstep::TickIndex k, double t_s, const RosvOutputs& out);
  RosvOutputMessage(const RosvOutputMessage&) = delete;
  RosvOutputMessage& operator=(const RosvOutputMessage&) = delete;
  const shoal_msg_AgentOutput& sample() const { return sample_; }

 private:
  shoal_msg_AgentOutput sample_{};
  comms::OutgoingFrames frames_;
};

}  // namespace shoal::rosv
