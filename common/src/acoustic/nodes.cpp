#include "shoal/common/acoustic/nodes.hpp"

namespace shoal {

std::string vehicle_node(int index) {
  // Appended rather than "v" + std::to_string(index): that form draws GCC 12's false
  // -Wrestrict warning (GCC bug 105329) on every fresh build.
  std::string name("v");
  name.append(std::to_string(index));
  return name;
}

std::optional<int> vehicle_index(std::string_view node) {
  if (node.size() < 2 || node[0] != 'v') return std::nullopt;
  if (node.size() > 2 && node[1] == '0') return std::nullopt;  // one spelling per vehicle
  int index = 0;
  for (const char c : node.substr(1)) {
    if (c < '0' || c > '9' || index > 1000000) return std::nullopt;
    index = index * 10 + (c - '0');
  }
  return index;
}

std::vector<std::string> node_names(int vehicle_count) {
  std::vector<std::string> names{std::string(kRosvNode)};
  for (int i = 0; i < vehicle_count; ++i) names.push_back(vehicle_node(i));
  return names;
}

}  // namespace shoal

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
