#pragma once
// The one IDL codec of AgentOutput (common/agent_output.hpp): the agent shells write an
// AgentOutputSample, physics reads with to_frame. Only the types generated from
// idl/shoal.idl; no DDS entity is touched.
#include <vector>

#include "shoal/common/agent_output.hpp"
#include "shoal/common/dds.hpp"
#include "shoal/common/modem_messages.hpp"

namespace shoal {

// AgentOutput{frame.id, k}, its sequences pointing into storage this object owns: keep it alive
// until the sample is written. Joint velocities go out with the thrusts (a vehicle), not
// without them (the ROSV).
class AgentOutputSample {
 public:
  AgentOutputSample(lockstep::TickIndex k, const AgentOutputFrame& frame);
  AgentOutputSample(const AgentOutputSample&) = delete;
  AgentOutputSample& operator=(const AgentOutputSample&) = delete;
  const shoal_msg_AgentOutput& sample() const { return sample_; }

 private:
  shoal_msg_AgentOutput sample_{};
  std::vector<double> thrusts_;
  std::vector<double> joints_;
  comms::OutgoingFrames frames_;
  std::vector<shoal_msg_PeerEstimate> peers_;
};

// The sample as its plain struct (at most 7 joint velocities are read; missing ones are 0).
AgentOutputFrame to_frame(const shoal_msg_AgentOutput& sample);

}  // namespace shoal
