// The object welded to four I-AUVs (four closed loops through btMultiBodyFixedConstraint): the
// welds hold, the loops stay finite, and the slightly heavy object takes the neutral swarm down
// slowly and level.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

class WorldSwarmTest : public shoal::test::ShoalTest {};

TEST_F(WorldSwarmTest, FourWeldedLoopsHoldWithZeroThrust) {
  const Scenario scenario = load_scenario_from_string("name: swarm\n", "swarm.yaml");
  World world(scenario);
  ASSERT_EQ(world.vehicle_count(), 4);
  ASSERT_TRUE(world.has_object());
  const auto [initial_m, initial_rad] = world.max_weld_error();
  EXPECT_LT(initial_m, 1e-12);
  EXPECT_LT(initial_rad, 1e-12);

  const Eigen::Isometry3d X_W_obj0 = world.X_W_obj();
  double worst_m = 0.0;
  double worst_rad = 0.0;
  const int per_second = static_cast<int>(std::lround(1.0 / world.substep_s()));
  for (int second = 0; second < 20; ++second) {
    world.step(per_second);
    const auto [m, rad] = world.max_weld_error();
    worst_m = std::max(worst_m, m);
    worst_rad = std::max(worst_rad, rad);
    // Grippers are filtered from the object they hold; nothing else touches in this scene.
    for (const Contact& c : world.contacts()) {
      ADD_FAILURE() << "contact " << c.body_a << " – " << c.body_b << " depth " << c.depth_m;
    }
    for (int i = 0; i < 4; ++i) {
      ASSERT_TRUE(world.X_W_V(i).matrix().allFinite()) << "vehicle " << i << " at " << second;
      ASSERT_TRUE(world.q(i).allFinite()) << "vehicle " << i << " at " << second;
    }
  }
  const Eigen::Isometry3d X_W_obj = world.X_W_obj();
  const Eigen::Vector3d moved = X_W_obj.translation() - X_W_obj0.translation();
  const double tilt_rad = Eigen::AngleAxisd(X_W_obj0.linear().transpose() * X_W_obj.linear()).angle();
  std::printf("20 s welded: worst weld %.3g m %.3g rad; object moved (%.4f %.4f %.4f) m, "
              "tilt %.3g rad\n",
              worst_m, worst_rad, moved.x(), moved.y(), moved.z(), tilt_rad);
  EXPECT_LT(worst_m, 1e-5);
  EXPECT_LT(worst_rad, 1e-5);
  // object.net_weight_n > 0 and neutral vehicles: the swarm sinks (+z in NED), level.
  EXPECT_GT(moved.z(), 0.1);
  EXPECT_LT(std::hypot(moved.x(), moved.y()), 0.05);
  EXPECT_LT(tilt_rad, 0.01);
}

// Unpowered (zero thrust, fixed joint references, no current) the welded swarm only loses
// energy: every step of the default substep, to rounding (1e-6 J against ~10⁵ J of potential
// energy).
TEST_F(WorldSwarmTest, UnpoweredWeldedSwarmNeverGainsEnergy) {
  const Scenario scenario = load_scenario_from_string("name: swarm\n", "swarm.yaml");
  World world(scenario);
  const double initial_j = world.mechanical_energy();
  double previous_j = initial_j;
  double worst_rise_j = 0.0;
  const int steps = static_cast<int>(std::lround(20.0 / world.substep_s()));
  for (int s = 0; s < steps; ++s) {
    world.step();
    const double energy_j = world.mechanical_energy();
    worst_rise_j = std::max(worst_rise_j, energy_j - previous_j);
    previous_j = energy_j;
  }
  std::printf("energy: %.3f J lost in 20 s; largest rise in one step %.3g J\n",
              initial_j - previous_j, worst_rise_j);
  EXPECT_LT(previous_j, initial_j);
  EXPECT_LT(worst_rise_j, 1e-6);
}

// The substep is a lever (DESIGN.md, "Bullet notes"): the unpowered, sinking swarm's object
// track at the default substep stays within 5 mm of the track at a quarter of it over 20 s
// (measured at 5 ms: 0.76 mm). The test, over the 300 s carry, is
// integration.world_carry_convergence.
TEST_F(WorldSwarmTest, ObjectTrackConvergesWithTheSubstep) {
  auto object_track = [](double substep_s) {
    const Scenario scenario = load_scenario_from_string(
        "name: swarm\n", "swarm.yaml", {"run.substep_s=" + std::to_string(substep_s)});
    World world(scenario);
    std::vector<Eigen::Vector3d> track;
    const int per_second = static_cast<int>(std::lround(1.0 / world.substep_s()));
    for (int second = 0; second < 20; ++second) {
      world.step(per_second);
      track.push_back(world.X_W_obj().translation());
    }
    return track;
  };
  const double substep_s = RunConfig{}.substep_s;
  const std::vector<Eigen::Vector3d> coarse = object_track(substep_s);
  const std::vector<Eigen::Vector3d> fine = object_track(substep_s / 4.0);
  double worst_m = 0.0;
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    worst_m = std::max(worst_m, (coarse[k] - fine[k]).norm());
  }
  // Two tracks of an object at rest would agree trivially: it must have sunk (measured: 1.57 m).
  const double moved_m = (coarse.back() - coarse.front()).norm();
  std::printf("object track, %.4g s against %.4g s over 20 s: largest gap %.3g m, object moved %.3g m\n",
              substep_s, substep_s / 4.0, worst_m, moved_m);
  EXPECT_GT(moved_m, 0.5);
  EXPECT_LT(worst_m, 5e-3);
}

}  // namespace
}  // namespace shoal::physics
