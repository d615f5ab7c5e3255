#pragma once
// Modem frames between the agents' DDS samples and the channel's plain structs, the one place
// every agent shell (shoal-vehicle, shoal-rosv) takes them from: ModemDeliveries in, the frames
// of an AgentOutput out. Only the types generated from idl/shoal.idl; no DDS entity is touched.
#include <cstdint>
#include <vector>

#include "shoal/common/acoustic/modem_frame.hpp"
#include "shoal/common/dds.hpp"

namespace shoal::comms {

// ModemDeliveries{dst, k} as the core takes it: every delivery in the sample's order.
std::vector<Delivery> to_deliveries(const shoal_msg_ModemDeliveries& message);

// One frame of a sample (ModemDeliveries, ModemTransmission, AgentOutput) as the cores take it.
ModemFrame to_frame(const shoal_msg_ModemFrame& frame);

// The frames of one AgentOutput sample: copies of the frames, held where the sample's
// `frames` sequence can point. Keep this alive until the sample is written.
class OutgoingFrames {
 public:
  explicit OutgoingFrames(const std::vector<ModemFrame>& frames);
  OutgoingFrames(const OutgoingFrames&) = delete;
  OutgoingFrames& operator=(const OutgoingFrames&) = delete;

  // Points sample.frames (and each frame's payload) at the storage held here.
  void point(shoal_msg_AgentOutput& sample);

 private:
  std::vector<std::vector<std::uint8_t>> payloads_;
  std::vector<shoal_msg_ModemFrame> frames_;
};

}  // namespace shoal::comms
