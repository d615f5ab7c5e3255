// The substep is chosen by a convergence test (issue 3; DESIGN.md, "Bullet notes"): over the
// 300 s carry under the test controller, the object's track at the default run.substep_s stays
// within 1 cm of its track at a quarter of it. Both runs command at the same ticks
// (run.tick_s), so only the integration differs. The arms are the compliant ones (issue 11: the
// default task; the soft drives let vehicles move relative to the object, where the stiff ones
// held the swarm as one body).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "carry_controller.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

class WorldCarryConvergenceTest : public shoal::test::ShoalTest {};

// The object's position at every tick of the 300 s carry with the given substep.
std::vector<Eigen::Vector3d> carried_object_track(double substep_s) {
  const Scenario scenario = load_scenario_from_string(
      "name: carry\nobstacles: []\nvehicles: {arm: {task: compliant}}\n", "carry.yaml",
      {"run.substep_s=" + std::to_string(substep_s)});
  World world(scenario);
  const test::CarryController controller(scenario, world);
  std::vector<Eigen::Vector3d> track;
  const int ticks = static_cast<int>(std::lround(300.0 / scenario.run.tick_s));
  track.reserve(static_cast<std::size_t>(ticks));
  test::run_ticks(world, controller, scenario, ticks,
                  [&](const World& w) { track.push_back(w.X_W_obj().translation()); });
  return track;
}

TEST_F(WorldCarryConvergenceTest, CarriedObjectTrackConvergesWithTheSubstep) {
  const double substep_s = RunConfig{}.substep_s;
  const std::vector<Eigen::Vector3d> coarse = carried_object_track(substep_s);
  const std::vector<Eigen::Vector3d> fine = carried_object_track(substep_s / 4.0);
  ASSERT_EQ(coarse.size(), fine.size());
  double worst_m = 0.0;
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    ASSERT_TRUE(coarse[k].allFinite() && fine[k].allFinite()) << "tick " << k;
    worst_m = std::max(worst_m, (coarse[k] - fine[k]).norm());
  }
  // Two tracks of an object that stayed put would agree trivially: it must have been carried.
  const double moved_m = (coarse.back() - coarse.front()).head<2>().norm();
  std::printf("carried object track, %.4g s against %.4g s over 300 s: largest gap %.3g m, object moved %.1f m\n",
              substep_s, substep_s / 4.0, worst_m, moved_m);
  EXPECT_GT(moved_m, 20.0);
  EXPECT_LT(worst_m, 0.01);
}

}  // namespace
}  // namespace shoal::physics
