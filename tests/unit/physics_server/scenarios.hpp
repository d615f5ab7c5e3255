#pragma once
// Inline scenarios shared by the physics server's tests.
#include <string>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/physics_server/world.hpp"

namespace shoal::physics::test {

// One vehicle with its arm and no obstacle; `overrides` as the launcher's --set.
inline Scenario single_vehicle_scenario(const std::vector<std::string>& overrides = {}) {
  const std::string text = R"(name: single_vehicle
run:
  substep_s: 0.002
vehicles:
  count: 1
object:
  connection_points:
    - position_m: [1.5, 1.0, -0.15]
obstacles: []
)";
  return load_scenario_from_string(text, "single_vehicle.yaml", overrides);
}

// Free vehicles (no object), at the default poses and postures.
inline WorldOptions free_vehicles() {
  WorldOptions options;
  options.with_object = false;
  return options;
}

}  // namespace shoal::physics::test
