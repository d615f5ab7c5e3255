#pragma once
// What an agent hands its modem and what the channel hands a receiver: the plain structs of
// the ModemFrame and Delivery IDL types (idl/shoal.idl; their codec is
// common/modem_messages.hpp). The agents, the channel and the in-process engine share them.
#include <cstdint>
#include <vector>

#include "shoal/common/acoustic/nodes.hpp"

namespace shoal::comms {

// One acoustic frame as an agent hands it to its modem (the ModemFrame topic's content).
struct ModemFrame {
  // sender; < node count
  NodeId src = 0;
  // kBroadcast or a node: addressing only, every node in range hears the frame
  NodeId dst = kBroadcast;
  // the sender's counter, carried through unchanged
  std::uint32_t seq = 0;
  // 1 .. comms.modem.max_message_bytes bytes
  std::vector<std::uint8_t> payload;
  bool operator==(const ModemFrame&) const = default;
};

// One frame handed to one receiver.
struct Delivery {
  ModemFrame frame;
  // [s] when the frame went on air
  double t_tx_s = 0.0;
  // [s] when it was handed to the receiver: t_{k−1} < t_rx_s <= t_k
  double t_rx_s = 0.0;
  bool operator==(const Delivery&) const = default;
};

}  // namespace shoal::comms
