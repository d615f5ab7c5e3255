// Compliant arms (issue 11): an external lateral force on one vehicle moves it relative to the
// object with its joints moving and its weld holding, where the rigid arm task holds it as one
// body. The force is 8 N across the track (y_V) at vehicle 0's centre, made by its own thrusters
// (a pure force: the allocator's wrench has no moment); nothing else is commanded: the other
// thrusters are off and every joint reference holds its start posture. The swarm is trimmed
// neutral (12.5 N light vehicles carrying the 50 N object) so only the push moves it.
//
// Measured (2026-12-16, 30 s push): compliant (40 N·m/rad, 20 N·m·s/rad) vehicle 0 moved
// 0.126 m relative to the object, joints up to 0.16 rad, weld error 1.8e-5 m; rigid
// (2000 N·m/rad, 100 N·m·s/rad) 0.0076 m, 0.010 rad, 2.3e-5 m. (At 12 N the rigid arm already
// gave 0.0116 m: the vehicle, with no attitude control here, turns about its arm.)
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "shoal/common/thruster_allocation.hpp"
#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

constexpr double kPush_n = 8.0;
constexpr double kPush_s = 30.0;

struct PushFigures {
  double moved_m = 0.0;        // |Δp_obj_V0|, vehicle 0 in the object frame
  double joints_rad = 0.0;     // max |q − q0| over its joints
  double weld_max_m = 0.0;     // its weld error, worst over the push
};

PushFigures push(const std::string& task) {
  const Scenario scenario = load_scenario_from_string(
      "name: push\nobstacles: []\nvehicles: {hull: {net_buoyancy_n: 12.5}, arm: {task: " + task + "}}\n",
      "push.yaml");
  World world(scenario);
  const ThrusterAllocator allocator(scenario.vehicles.thrusters);
  Vector6d wrench = Vector6d::Zero();
  wrench(1) = kPush_n;
  const ThrustAllocation thrust = allocator.allocate(wrench);
  EXPECT_EQ(thrust.scale, 1.0);
  world.set_thrust_commands(0, thrust.thrusts_n);

  const auto p_obj_V0 = [&]() -> Eigen::Vector3d { return (world.X_W_obj().inverse() * world.X_W_V(0)).translation(); };
  const Eigen::Vector3d start = p_obj_V0();
  const Vector7d q0 = world.q(0);
  PushFigures f;
  const int substeps = static_cast<int>(std::lround(kPush_s / scenario.run.substep_s));
  for (int s = 0; s < substeps; ++s) {
    world.step();
    f.weld_max_m = std::max(f.weld_max_m, world.weld_error_m(0));
  }
  f.moved_m = (p_obj_V0() - start).norm();
  f.joints_rad = (world.q(0) - q0).cwiseAbs().maxCoeff();
  std::printf("%-9s a %.0f N push for %.0f s: vehicle 0 moved %.4f m relative to the object, joints up to "
              "%.4f rad, weld error max %.3g m\n",
              task.c_str(), kPush_n, kPush_s, f.moved_m, f.joints_rad, f.weld_max_m);
  return f;
}

class WorldComplianceTest : public shoal::test::ShoalTest {};

TEST_F(WorldComplianceTest, APushMovesAVehicleRelativeToTheObjectOnlyWithCompliantArms) {
  const PushFigures compliant = push("compliant");
  EXPECT_GE(compliant.moved_m, 0.1);
  EXPECT_GT(compliant.joints_rad, 0.05);
  EXPECT_LT(compliant.weld_max_m, 1e-4);
  const PushFigures rigid = push("rigid");
  EXPECT_LT(rigid.moved_m, 0.01);
  EXPECT_LT(rigid.weld_max_m, 1e-4);
}

}  // namespace
}  // namespace shoal::physics
