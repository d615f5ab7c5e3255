#include "shoal/comms/nodes.hpp"

#include "shoal/common/scenario.hpp"

namespace shoal::comms {

std::optional<NodeId> node_id(std::string_view name, int vehicle_count) {
  if (name == kRosvNode) return NodeId{0};
  const std::optional<int> index = vehicle_index(name);
  if (!index || *index >= vehicle_count) return std::nullopt;
  return static_cast<NodeId>(*index + 1);
}

std::string node_name(NodeId id) {
  return id == 0 ? std::string(kRosvNode) : vehicle_node(static_cast<int>(id) - 1);
}

}  // namespace shoal::comms
