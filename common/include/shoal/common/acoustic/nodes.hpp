#pragma once
// Nodes on the acoustic channel by number. A node's id is its producer id in the lockstep
// barriers and its index in node_names(): the ROSV is 0, vehicle v<i> is i + 1
// (idl/shoal.idl: "the ROSV is 0, vehicle i is i (1..n)").
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shoal/common/lockstep.hpp"

namespace shoal {

// Node names on the channel: the ROSV is "rosv", vehicle i is "v<i>".
inline constexpr std::string_view kRosvNode = "rosv";
std::string vehicle_node(int index);
std::optional<int> vehicle_index(std::string_view node);  // "v2" → 2; anything else → nullopt
std::vector<std::string> node_names(int vehicle_count);   // rosv, v0, v1, ...

}  // namespace shoal

namespace shoal::comms {

using NodeId = lockstep::ProducerId;
// ModemFrame.dst of a frame for every node in range (idl BROADCAST). Frames are heard by every
// node in range whatever their dst: dst is addressing only.
inline constexpr NodeId kBroadcast = 65535;

// "rosv" → 0, "v<i>" → i + 1; nullopt for a name that is not a node of a swarm of
// vehicle_count vehicles.
std::optional<NodeId> node_id(std::string_view name, int vehicle_count);
// 0 → "rosv", i → "v<i−1>".
std::string node_name(NodeId id);

}  // namespace shoal::comms
