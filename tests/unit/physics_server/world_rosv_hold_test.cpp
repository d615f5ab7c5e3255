// The ROSV as a kinematic surface body moved by its commanded velocity, hold() for a vehicle whose
// agent has left the live set, the per-vehicle accessors, and a trim the world refuses (issue 3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "scenarios.hpp"
#include "shoal/common/thruster_allocation.hpp"
#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

class WorldRosvHoldTest : public shoal::test::ShoalTest {};

double yaw_of(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

TEST_F(WorldRosvHoldTest, RosvStartsOnTheFirstWaypointAndMovesAsItsVelocityIntegrates) {
  const Scenario scenario = test::single_vehicle_scenario({"track.waypoints_m=[[10, 5], [40, 35]]"});
  World world(scenario, test::free_vehicles());
  // On the surface at the first waypoint, level, heading along the first leg (45°).
  const Eigen::Isometry3d X_W_R0 = world.X_W_R();
  EXPECT_TRUE(X_W_R0.translation().isApprox(Eigen::Vector3d(10.0, 5.0, 0.0), 1e-15));
  EXPECT_NEAR(yaw_of(X_W_R0.linear()), std::numbers::pi / 4.0, 1e-15);
  EXPECT_NEAR(X_W_R0.linear()(2, 2), 1.0, 1e-15);
  EXPECT_EQ(world.v_W_R(), Eigen::Vector3d::Zero());
  world.step(100);
  EXPECT_TRUE(world.X_W_R().isApprox(X_W_R0, 1e-15)) << "moved without a velocity";

  // A held velocity: p += v·h and yaw += r·h every substep; v's z is dropped.
  const Eigen::Vector3d v_W(0.3, -0.2, 0.7);
  const double r_rps = 0.01;
  world.set_rosv_velocity(v_W, r_rps);
  EXPECT_EQ(world.v_W_R(), Eigen::Vector3d(0.3, -0.2, 0.0));
  const double t0 = world.time_s();
  const int steps = static_cast<int>(std::lround(10.0 / world.substep_s()));
  for (int s = 0; s < steps; ++s) {
    world.step();
    ASSERT_EQ(world.X_W_R().translation().z(), 0.0) << "at step " << s;
  }
  const double t = world.time_s() - t0;
  const Eigen::Vector3d expected = Eigen::Vector3d(10.0, 5.0, 0.0) + Eigen::Vector3d(0.3, -0.2, 0.0) * t;
  EXPECT_LT((world.X_W_R().translation() - expected).norm(), 1e-9);
  EXPECT_NEAR(yaw_of(world.X_W_R().linear()), std::numbers::pi / 4.0 + r_rps * t, 1e-9);
  EXPECT_NEAR(world.X_W_R().linear()(2, 2), 1.0, 1e-15);  // still level

  // Held until changed: zero stops it where it is.
  world.set_rosv_velocity(Eigen::Vector3d::Zero(), 0.0);
  const Eigen::Isometry3d X_W_R1 = world.X_W_R();
  world.step(100);
  EXPECT_TRUE(world.X_W_R().isApprox(X_W_R1, 1e-15));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(world.set_rosv_velocity(Eigen::Vector3d(nan, 0.0, 0.0), 0.0), std::invalid_argument);
  EXPECT_THROW(world.set_rosv_velocity(Eigen::Vector3d::Zero(), nan), std::invalid_argument);
}

// A vehicle of the welded swarm thrusts and turns a joint, then its agent dies: after hold() its
// thrusts decay to zero through their lag and its joint references stay where they were, while
// the welds keep holding.
TEST_F(WorldRosvHoldTest, HeldVehicleDropsItsThrustAndKeepsItsJointReferences) {
  const Scenario scenario = load_scenario_from_string("name: hold\nobstacles: []\n", "hold.yaml");
  World world(scenario);
  const int dead = 1;
  const ThrusterAllocator allocator(scenario.vehicles.thrusters);
  Vector6d tau_V;
  tau_V << 60.0, 0.0, -40.0, 0.0, 0.0, 10.0;
  Vector7d qdot = Vector7d::Zero();
  qdot[0] = 0.02;
  world.set_thrust_commands(dead, allocator.allocate(tau_V).thrusts_n);
  world.set_joint_velocity_commands(dead, qdot);
  const int per_tick = static_cast<int>(std::lround(scenario.run.tick_s / world.substep_s()));
  world.step(50 * per_tick);  // 1 s
  const Vector7d q_ref_before = world.q_ref(dead);
  EXPECT_NEAR(q_ref_before[0] - default_posture()[0], 0.02 * world.time_s(), 1e-12);
  const double thrust_before = world.thrusts_n(dead).norm();
  ASSERT_GT(thrust_before, 10.0);

  world.hold(dead);
  EXPECT_EQ(world.q_ref(dead), q_ref_before);
  double previous = thrust_before;
  for (int k = 0; k < 150; ++k) {  // 3 s of ticks; the physics core calls hold() every tick
    world.hold(dead);
    world.step(per_tick);
    const double thrust = world.thrusts_n(dead).norm();
    ASSERT_LT(thrust, previous) << "tick " << k;
    previous = thrust;
    ASSERT_EQ(world.q_ref(dead), q_ref_before) << "tick " << k;
  }
  const double lag_s = scenario.vehicles.thrusters.time_constant_s;
  std::printf("thrust %.3f N before hold, %.3g N 3 s after (lag %.2f s); weld %.3g m, %.3g N\n",
              thrust_before, previous, lag_s, world.weld_error_m(dead), world.weld_force_n(dead));
  EXPECT_LT(previous, thrust_before * std::exp(-3.0 / lag_s) * 1.01);
  EXPECT_LT(previous, 1e-4);
  for (int i = 0; i < world.vehicle_count(); ++i) {
    EXPECT_LT(world.weld_error_m(i), 1e-4) << "vehicle " << i;
    EXPECT_LE(world.weld_error_m(i), world.max_weld_error().first);
    EXPECT_TRUE(std::isfinite(world.weld_force_n(i)));
  }
}

TEST_F(WorldRosvHoldTest, AccessorsWithoutTheObjectOrOutOfRange) {
  World world(test::single_vehicle_scenario(), test::free_vehicles());
  EXPECT_EQ(world.weld_error_m(0), 0.0);
  world.step();
  EXPECT_EQ(world.weld_force_n(0), 0.0);
  EXPECT_EQ(world.q_ref(0), default_posture());
  EXPECT_THROW(world.v_W_obj(), std::logic_error);
  EXPECT_THROW(world.w_W_obj(), std::logic_error);
  EXPECT_THROW(world.hold(1), std::out_of_range);
  EXPECT_THROW(world.q_ref(-1), std::out_of_range);
  EXPECT_THROW(world.weld_error_m(1), std::out_of_range);
  EXPECT_THROW(world.weld_force_n(1), std::out_of_range);
}

// The scenario loader cannot see the arm's displacement, so a net buoyancy that leaves the hull
// a negative volume passes the load and is refused by the world's trim, naming the key.
TEST_F(WorldRosvHoldTest, TrimThatLeavesTheHullNoVolumeIsRefusedNamingTheKey) {
  const Scenario scenario = test::single_vehicle_scenario({"vehicles.hull.net_buoyancy_n=-1600"});
  try {
    World world(scenario, test::free_vehicles());
    ADD_FAILURE() << "the world was built";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("vehicles.hull.net_buoyancy_n"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace shoal::physics
