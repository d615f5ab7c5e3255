// Four I-AUVs carrying the object along the track under the test controller (issue 3): the
// welds hold to a tenth of a millimetre over the 300 s carry and nothing goes NaN; the welds
// carry the object's net weight; powered, the swarm never gains more energy than the
// thrusters put in.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "carry_controller.hpp"
#include "shoal/common/thruster_allocation.hpp"
#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

// The default swarm on the default track, no obstacle (the default one lies on the track).
Scenario carry_scenario(const std::vector<std::string>& overrides = {}) {
  return load_scenario_from_string("name: carry\nobstacles: []\n", "carry.yaml", overrides);
}

class WorldCarryTest : public shoal::test::ShoalTest {};

TEST_F(WorldCarryTest, FourVehiclesCarryTheObjectAlongTheTrackWithTightWelds) {
  const Scenario scenario = carry_scenario();
  World world(scenario);
  const test::CarryController controller(scenario, world);
  const Eigen::Vector3d p_W_obj0 = world.X_W_obj().translation();
  const Eigen::Vector3d& u_W = controller.track_direction_W();

  const int ticks = static_cast<int>(std::lround(300.0 / scenario.run.tick_s));
  double worst_weld_m = 0.0;
  double worst_weld_rad = 0.0;
  double worst_lag_m = 0.0;  // |object − reference| after the ramp
  bool finite = true;
  test::run_ticks(world, controller, scenario, ticks, [&](const World& w) {
    for (int i = 0; i < w.vehicle_count(); ++i) {
      finite = finite && w.X_W_V(i).matrix().allFinite() && w.v_W_V(i).allFinite() &&
               w.q(i).allFinite() && w.thrusts_n(i).allFinite() && std::isfinite(w.weld_force_n(i));
      worst_weld_m = std::max(worst_weld_m, w.weld_error_m(i));
    }
    finite = finite && w.X_W_obj().matrix().allFinite();
    worst_weld_rad = std::max(worst_weld_rad, w.max_weld_error().second);
    const double t = w.time_s();
    if (t > 40.0) {
      const Eigen::Vector3d p_ref = p_W_obj0 + controller.along_track_m(t) * u_W;
      worst_lag_m = std::max(worst_lag_m, (w.X_W_obj().translation() - p_ref).norm());
    }
  });
  ASSERT_TRUE(finite);
  const Eigen::Vector3d moved = world.X_W_obj().translation() - p_W_obj0;
  const double speed = world.v_W_obj().dot(u_W);
  std::printf("300 s carry: worst weld %.3g m %.3g rad; object moved (%.3f %.3f %.3f) m, "
              "speed %.4f m/s, worst distance from the reference after 40 s %.3g m\n",
              worst_weld_m, worst_weld_rad, moved.x(), moved.y(), moved.z(), speed, worst_lag_m);
  EXPECT_LT(worst_weld_m, 1e-4);
  EXPECT_NEAR(moved.dot(u_W), controller.along_track_m(300.0), 0.1);
  EXPECT_NEAR(speed, scenario.track.speed_mps, 0.005);
  EXPECT_LT(worst_lag_m, 0.1);
  for (const Contact& c : world.contacts()) {
    ADD_FAILURE() << "contact " << c.body_a << " – " << c.body_b << " depth " << c.depth_m;
  }
}

// Hovering (reference speed 0), the four welds carry the object's net weight between them.
TEST_F(WorldCarryTest, HoveringSwarmCarriesTheObjectsNetWeightThroughTheWelds) {
  const Scenario scenario = carry_scenario();
  World world(scenario);
  EXPECT_EQ(world.weld_force_n(0), 0.0);  // before the first step
  const test::CarryController controller(scenario, world, {}, 0.0);
  test::run_ticks(world, controller, scenario, static_cast<int>(std::lround(60.0 / scenario.run.tick_s)),
                  [](const World&) {});
  const double share_n = scenario.object.net_weight_n / world.vehicle_count();
  double sum_n = 0.0;
  for (int i = 0; i < world.vehicle_count(); ++i) {
    std::printf("weld %d: %.4f N, error %.3g m\n", i, world.weld_force_n(i), world.weld_error_m(i));
    sum_n += world.weld_force_n(i);
    EXPECT_NEAR(world.weld_force_n(i), share_n, 0.1 * share_n) << "vehicle " << i;
  }
  std::printf("sum %.4f N against the object's net weight %.4f N; object speed %.3g m/s\n", sum_n,
              scenario.object.net_weight_n, world.v_W_obj().norm());
}

// Powered (the test controller's thrust, zero joint velocity commands, so the joint drives are
// passive springs and dampers that add no work), the swarm's mechanical energy never rises by
// more than the work the thrusters put in. Per substep, W = h·(F·v̄ + T·ω̄) for each hull, with
// the thrust wrench (F, T) in W about V's origin and v̄, ω̄ the means of the hull's velocities
// at the substep's two ends. Stated tolerances: from the start, E(t) − E(0) <= ΣW + 1e-4 J at
// every substep; within one substep, ΔE <= W + 2e-4 J, the semi-implicit integrator's own energy
// error on the restoring forces (O(h²) per step: measured 8.1e-5 J at 5 ms, 1.2e-5 J at 2.5 ms,
// 1.4e-6 J at 1.25 ms, without damping). With the scenario's damping and with all of it off.
struct PoweredRun {
  double worst_step_excess_j = -1e300;        // max over substeps of ΔE − W
  double worst_cumulative_excess_j = -1e300;  // max over substeps of E(t) − E(0) − ΣW
  double work_j = 0.0;                        // ΣW
  double energy_change_j = 0.0;               // E(end) − E(0)
};

PoweredRun powered_run(const Scenario& scenario, const WorldOptions& options, double seconds) {
  World world(scenario, options);
  const test::CarryController controller(scenario, world);
  const Matrix6Xd H = thruster_matrix(scenario.vehicles.thrusters.layout);
  const auto n = static_cast<std::size_t>(world.vehicle_count());
  const int substeps = static_cast<int>(std::lround(scenario.run.tick_s / scenario.run.substep_s));
  const double h = world.substep_s();
  PoweredRun run;
  const double initial_j = world.mechanical_energy();
  double previous_j = initial_j;
  std::vector<Eigen::Matrix3d> R_W_V(n);
  std::vector<Eigen::Vector3d> v_W(n), w_W(n);
  for (int k = 0; k < static_cast<int>(std::lround(seconds / scenario.run.tick_s)); ++k) {
    controller.command(world);
    for (int s = 0; s < substeps; ++s) {
      for (std::size_t i = 0; i < n; ++i) {
        R_W_V[i] = world.X_W_V(static_cast<int>(i)).linear();
        v_W[i] = world.v_W_V(static_cast<int>(i));
        w_W[i] = world.w_W_V(static_cast<int>(i));
      }
      world.step();
      double work_j = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const int vehicle = static_cast<int>(i);
        // This substep's thrusts (the lag advances at its start), turned with the hull's attitude
        // at its start, as the world applies them.
        const Vector6d tau_V = H * world.thrusts_n(vehicle);
        const Eigen::Vector3d F_W = R_W_V[i] * tau_V.head<3>();
        const Eigen::Vector3d T_W = R_W_V[i] * tau_V.tail<3>();
        work_j += h * (F_W.dot(0.5 * (v_W[i] + world.v_W_V(vehicle))) +
                       T_W.dot(0.5 * (w_W[i] + world.w_W_V(vehicle))));
      }
      const double energy_j = world.mechanical_energy();
      run.work_j += work_j;
      run.worst_step_excess_j = std::max(run.worst_step_excess_j, energy_j - previous_j - work_j);
      run.worst_cumulative_excess_j =
          std::max(run.worst_cumulative_excess_j, energy_j - initial_j - run.work_j);
      previous_j = energy_j;
    }
  }
  run.energy_change_j = previous_j - initial_j;
  return run;
}

void expect_no_energy_beyond_the_work(const PoweredRun& run, const char* label) {
  std::printf("%s: thrust work %.4f J, energy change %.4f J; worst excess over the work from the "
              "start %.3g J, in one substep %.3g J\n",
              label, run.work_j, run.energy_change_j, run.worst_cumulative_excess_j,
              run.worst_step_excess_j);
  EXPECT_LE(run.worst_cumulative_excess_j, 1e-4) << label;
  EXPECT_LE(run.worst_step_excess_j, 2e-4) << label;
  EXPECT_GT(run.work_j, 1.0) << label;  // the thrusters did work: the check had something to check
}

TEST_F(WorldCarryTest, PoweredSwarmNeverGainsMoreEnergyThanTheThrustersPutIn) {
  expect_no_energy_beyond_the_work(powered_run(carry_scenario(), {}, 60.0), "damped");

  const std::string zero = "[0, 0, 0, 0, 0, 0]";
  const Scenario undamped = carry_scenario({"vehicles.hydrodynamics.linear_damping=" + zero,
                                            "vehicles.hydrodynamics.quadratic_damping=" + zero,
                                            "object.hydrodynamics.linear_damping=" + zero,
                                            "object.hydrodynamics.quadratic_damping=" + zero});
  WorldOptions no_link_drag;
  no_link_drag.link_drag = {0.0, 0.0, 0.0};
  expect_no_energy_beyond_the_work(powered_run(undamped, no_link_drag, 60.0), "undamped");
}

}  // namespace
}  // namespace shoal::physics
