// Static spherical obstacles (scenario.obstacles) are colliders in the world (issue 3): a vehicle
// driven into one and the sinking object landing on one produce contacts that name the obstacle
// and the body, with their depth, and nothing passes through.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "carry_controller.hpp"
#include "scenarios.hpp"
#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

class WorldObstaclesTest : public shoal::test::ShoalTest {};

// The deepest contact between "obstacle0" and a body whose name starts with `prefix`; -1 if none.
double deepest_contact_m(const World& world, const std::string& prefix) {
  double deepest = -1.0;
  for (const Contact& c : world.contacts()) {
    const bool a_is_obstacle = c.body_a == "obstacle0";
    const bool b_is_obstacle = c.body_b == "obstacle0";
    const std::string& other = a_is_obstacle ? c.body_b : c.body_a;
    if ((a_is_obstacle || b_is_obstacle) && other.starts_with(prefix)) {
      deepest = std::max(deepest, c.depth_m);
    }
  }
  return deepest;
}

// Vehicle 0 (free, at (0, 0, 10) m heading north) is driven by the test controller towards a
// reference running at 0.5 m/s straight into a 10 m sphere whose front lies 4.4 m ahead: the
// controller pushes harder and harder (up to its thrusters' limits) and the sphere stops it. (A
// small sphere only deflects it: an arm link touches first and the vehicle slides under.)
TEST_F(WorldObstaclesTest, VehicleDrivenIntoAnObstacleTouchesItAndStopsThere) {
  const Eigen::Vector3d center_W(9.4, 0.0, 10.0);
  const double radius_m = 5.0;
  const Scenario scenario = test::single_vehicle_scenario(
      {"run.substep_s=0.005", "obstacles.0.center_m=[9.4, 0, 10]", "obstacles.0.diameter_m=10"});
  World world(scenario, test::free_vehicles());
  ASSERT_TRUE(world.contacts().empty());
  const shoal::test::CarryController controller(scenario, world, {.ramp_s = 2.0}, 0.5);

  const double hull_half_length = scenario.vehicles.hull.size_m.x() / 2.0;
  double deepest_m = -1.0;
  double first_touch_s = -1.0;
  double furthest_x = -1e9;
  double closest_body_m = 1e9;  // the nearest any body's centre came to the sphere's centre
  shoal::test::run_ticks(
      world, controller, scenario, static_cast<int>(std::lround(30.0 / scenario.run.tick_s)),
      [&](const World& w) {
        const double depth = deepest_contact_m(w, "v0.");
        if (depth > 0.0 && first_touch_s < 0.0) first_touch_s = w.time_s();
        deepest_m = std::max(deepest_m, depth);
        furthest_x = std::max(furthest_x, w.X_W_V(0).translation().x());
        closest_body_m = std::min(closest_body_m, (w.X_W_V(0).translation() - center_W).norm());
        for (const Eigen::Isometry3d& X_W_L : w.link_poses(0)) {
          closest_body_m = std::min(closest_body_m, (X_W_L.translation() - center_W).norm());
        }
      });
  std::printf("first touch at %.2f s, deepest %.3g m, hull centre at most at x = %.4f m "
              "(sphere front %.1f m), closest body centre %.4f m from the sphere's (radius %.1f), "
              "reference at %.2f m\n",
              first_touch_s, deepest_m, furthest_x, center_W.x() - radius_m, closest_body_m,
              radius_m, controller.along_track_m(world.time_s()));
  EXPECT_GT(first_touch_s, 0.0) << "no contact named obstacle0 and v0.*";
  EXPECT_GT(deepest_m, 0.0);
  EXPECT_LT(deepest_m, 0.05);
  // Stopped at the sphere, though the reference is 10 m past it; no body's centre got in.
  EXPECT_LT(furthest_x, center_W.x() - radius_m - hull_half_length + 0.05);
  EXPECT_GT(closest_body_m, radius_m);
  EXPECT_GT(controller.along_track_m(world.time_s()), 10.0);
  // Still pressed against it at the end, listed with the vehicle's body.
  EXPECT_GT(deepest_contact_m(world, "v0."), 0.0);
  for (const Contact& c : world.contacts()) {
    EXPECT_TRUE(c.body_a == "obstacle0" || c.body_b == "obstacle0") << c.body_a << " – " << c.body_b;
  }
}

// The unpowered welded swarm sinks (the object is heavy in water) onto a sphere below the
// object: the object lands on it and stays on top.
TEST_F(WorldObstaclesTest, SinkingObjectLandsOnAnObstacleBelow) {
  const Scenario scenario = load_scenario_from_string(
      "name: landing\nobstacles:\n  - {center_m: [0, 0, 12.5], diameter_m: 2}\n", "landing.yaml");
  World world(scenario);
  const double object_bottom_z0 = world.X_W_obj().translation().z() + scenario.object.size_m.z() / 2.0;
  const double sphere_top_z = 12.5 - 1.0;
  double deepest_m = -1.0;
  double deepest_bottom_z = -1e9;
  const int per_second = static_cast<int>(std::lround(1.0 / world.substep_s()));
  for (int second = 0; second < 30; ++second) {
    world.step(per_second);
    deepest_m = std::max(deepest_m, deepest_contact_m(world, "object"));
    deepest_bottom_z = std::max(deepest_bottom_z,
                               world.X_W_obj().translation().z() + scenario.object.size_m.z() / 2.0);
  }
  std::printf("object bottom from z = %.3f m down to %.4f m (sphere top %.1f m); deepest contact "
              "%.3g m; welds %.3g m\n",
              object_bottom_z0, deepest_bottom_z, sphere_top_z, deepest_m, world.max_weld_error().first);
  EXPECT_GT(deepest_m, 0.0) << "no contact named obstacle0 and object";
  EXPECT_LT(deepest_m, 0.05);
  EXPECT_LT(deepest_bottom_z, sphere_top_z + 0.05);
  EXPECT_GT(deepest_bottom_z, sphere_top_z - 0.05);  // it got there
  EXPECT_LT(world.max_weld_error().first, 1e-4);
}

}  // namespace
}  // namespace shoal::physics
