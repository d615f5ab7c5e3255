#include "shoal/common/modem_messages.hpp"

#include <span>
#include <utility>

namespace shoal::comms {

ModemFrame to_frame(const shoal_msg_ModemFrame& frame) {
  const auto payload = dds::sequence_view(frame.payload);
  return {.src = frame.src, .dst = frame.dst, .seq = frame.seq, .payload = {payload.begin(), payload.end()}};
}

std::vector<Delivery> to_deliveries(const shoal_msg_ModemDeliveries& message) {
  std::vector<Delivery> out;
  out.reserve(message.deliveries._length);
  for (const shoal_msg_Delivery& d : dds::sequence_view(message.deliveries)) {
    Delivery delivery;
    delivery.frame = to_frame(d.frame);
    delivery.t_tx_s = d.t_tx;
    delivery.t_rx_s = d.t_rx;
    out.push_back(std::move(delivery));
  }
  return out;
}

OutgoingFrames::OutgoingFrames(const std::vector<ModemFrame>& frames)
    : payloads_(frames.size()), frames_(frames.size()) {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    payloads_[i] = frames[i].payload;
    frames_[i].src = frames[i].src;
    frames_[i].dst = frames[i].dst;
    frames_[i].seq = frames[i].seq;
    dds::point_sequence(frames_[i].payload, std::span<std::uint8_t>(payloads_[i]));
  }
}

void OutgoingFrames::point(shoal_msg_AgentOutput& sample) {
  dds::point_sequence(sample.frames, std::span<shoal_msg_ModemFrame>(frames_));
}

}  // namespace shoal::comms
