// One I-AUV with its arm in water (DESIGN.md, "Geometry and vehicle defaults"; eq. 17): trimmed
// at load it stays put with zero thrust; released at 20° of roll it oscillates with the period
// of its metacentric stiffness and decays with damping; under constant surge thrust it reaches
// the speed the scenario's damping predicts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "scenarios.hpp"
#include "shoal/common/arm_kinematics.hpp"
#include "shoal/common/thruster_allocation.hpp"
#include "shoal/physics_server/body_model.hpp"
#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

constexpr double kPi = std::numbers::pi;

// Roll φ of R_W_V = Rz·Ry·Rx (Fossen's zyx).
double roll_of(const Eigen::Matrix3d& R) { return std::atan2(R(2, 1), R(2, 2)); }

class WorldHydrostaticsTest : public shoal::test::ShoalTest {};

// With the stiff drives: the trim is computed at the start posture, and the compliant arm's soft
// drives let the arm sag under its links' net weight, which moves the centre of gravity (measured
// with the compliant task: 4.3 mm drift and 0.007 rad tilt over 60 s, issue 11).
TEST_F(WorldHydrostaticsTest, TrimmedVehicleWithArmAndZeroThrustStaysPut) {
  const Scenario scenario = test::single_vehicle_scenario({"vehicles.arm.task=rigid"});
  World world(scenario, test::free_vehicles());
  const VehicleTrim& trim = world.trim(0);
  // Trimmed in force: buoyancy of hull + arm = weight of hull + arm.
  EXPECT_NEAR(scenario.ocean.density_kg_m3 * trim.volume_m3, trim.dry_mass_kg, 1e-9);
  // ... and in moment: the combined centre of buoyancy straight above the centre of gravity.
  EXPECT_TRUE((trim.p_V_CG - trim.p_V_CB).isApprox(
      Eigen::Vector3d(0.0, 0.0, scenario.vehicles.hull.cb_above_cg_m), 1e-12));

  const Eigen::Isometry3d X_W_V0 = world.X_W_V(0);
  const int steps = static_cast<int>(std::lround(60.0 / world.substep_s()));
  double worst_m = 0.0;
  for (int s = 0; s < steps; ++s) {
    world.step();
    worst_m = std::max(worst_m, (world.X_W_V(0).translation() - X_W_V0.translation()).norm());
  }
  const double tilt_rad =
      Eigen::AngleAxisd(X_W_V0.linear().transpose() * world.X_W_V(0).linear()).angle();
  std::printf("60 s drift: largest %.3g m, tilt at the end %.3g rad\n", worst_m, tilt_rad);
  EXPECT_LT(worst_m, 1e-3);
}

// The vehicle's inertia about its centre of gravity as Bullet holds it (dry + added), from the
// same geometry the world is built from.
Eigen::Matrix3d inertia_about_cg(const Scenario& scenario, const Vector7d& q,
                                 const Eigen::Vector3d& p_V_CG) {
  const VehiclesConfig& v = scenario.vehicles;
  const double mf = 1.0 + v.hydrodynamics.added_mass_ratio;
  const double inf = 1.0 + v.hydrodynamics.added_inertia_ratio;
  auto parallel = [](double m, const Eigen::Vector3d& r) {
    return m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  };
  const BodyGeometry hull = hull_geometry(v);
  Eigen::Matrix3d I = Eigen::Matrix3d(inf * hull.inertia_C.asDiagonal()) +
                      parallel(mf * hull.mass_kg, -p_V_CG);
  const ArmKinematics kinematics(v.arm);
  const auto X_B_L = kinematics.link_poses(q);
  const Eigen::Isometry3d X_V_B = to_isometry(v.arm.mount);
  for (int i = 0; i < 7; ++i) {
    const BodyGeometry link = arm_link_geometry(v.arm, i);
    const Eigen::Isometry3d X_V_C = X_V_B * X_B_L[static_cast<std::size_t>(i)] * link.X_L_C;
    const Eigen::Matrix3d R = X_V_C.linear();
    I += R * (inf * link.inertia_C).asDiagonal() * R.transpose() +
         parallel(mf * link.mass_kg, X_V_C.translation() - p_V_CG);
  }
  return I;
}

// Times of the upward zero crossings of φ(t) over `seconds`, and the largest |φ| in each half.
struct RollRun {
  std::vector<double> crossings_s;
  double first_peak_rad = 0.0;
  double last_peak_rad = 0.0;
};
RollRun release_at_roll(const Scenario& scenario, const WorldOptions& options, double roll_rad,
                        double seconds) {
  World world(scenario, options);
  Eigen::Isometry3d X = world.X_W_V(0);
  X.linear() = X.linear() * Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  world.set_vehicle_state(0, X, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  RollRun run;
  double previous = roll_of(world.X_W_V(0).linear());
  const int steps = static_cast<int>(std::lround(seconds / world.substep_s()));
  for (int s = 0; s < steps; ++s) {
    world.step();
    const double phi = roll_of(world.X_W_V(0).linear());
    if (previous < 0.0 && phi >= 0.0) {
      run.crossings_s.push_back(world.time_s() - world.substep_s() * phi / (phi - previous));
    }
    if (s < steps / 4) run.first_peak_rad = std::max(run.first_peak_rad, std::abs(phi));
    if (s >= 3 * steps / 4) run.last_peak_rad = std::max(run.last_peak_rad, std::abs(phi));
    previous = phi;
  }
  return run;
}

TEST_F(WorldHydrostaticsTest, RollPeriodMatchesMetacentricStiffnessAndDampingMakesItDecay) {
  const Scenario undamped = test::single_vehicle_scenario(
      {"vehicles.hydrodynamics.linear_damping=[0, 0, 0, 0, 0, 0]",
       "vehicles.hydrodynamics.quadratic_damping=[0, 0, 0, 0, 0, 0]"});
  WorldOptions no_drag = test::free_vehicles();
  no_drag.link_drag = LinkDragConfig{0.0, 0.0, 0.0};

  World probe(undamped, no_drag);
  const VehicleTrim trim = probe.trim(0);
  const Eigen::Matrix3d I = inertia_about_cg(undamped, default_posture(), trim.p_V_CG);
  // Roll about the centre of gravity with yaw free: the arm hanging off the bow couples them
  // through I_xz (I_xy = I_yz = 0 by symmetry), so the roll inertia is I_xx − I_xz²/I_zz.
  const double I_roll = I(0, 0) - I(0, 2) * I(0, 2) / I(2, 2);
  const double stiffness = undamped.ocean.density_kg_m3 * undamped.ocean.gravity_mps2 *
                           trim.volume_m3 * undamped.vehicles.hull.cb_above_cg_m;
  const double expected_s = 2.0 * kPi * std::sqrt(I_roll / stiffness);

  const RollRun free = release_at_roll(undamped, no_drag, 20.0 * kPi / 180.0, 6.0 * expected_s);
  ASSERT_GE(free.crossings_s.size(), 3u);
  const double period_s = (free.crossings_s.back() - free.crossings_s.front()) /
                          static_cast<double>(free.crossings_s.size() - 1);
  std::printf("roll period %.4f s, expected %.4f s (I_xx %.3f, I_xz %.3f, I_zz %.3f kg·m²)\n",
              period_s, expected_s, I(0, 0), I(0, 2), I(2, 2));
  EXPECT_NEAR(period_s, expected_s, 0.05 * expected_s);
  EXPECT_GT(free.last_peak_rad, 0.9 * free.first_peak_rad);  // no damping: no decay

  const Scenario damped = test::single_vehicle_scenario();
  const RollRun decaying =
      release_at_roll(damped, test::free_vehicles(), 20.0 * kPi / 180.0, 6.0 * expected_s);
  std::printf("damped: first-quarter peak %.4f rad, last-quarter peak %.4f rad\n",
              decaying.first_peak_rad, decaying.last_peak_rad);
  EXPECT_LT(decaying.last_peak_rad, 0.5 * decaying.first_peak_rad);
}

TEST_F(WorldHydrostaticsTest, ConstantSurgeThrustReachesTheSpeedTheDampingPredicts) {
  const Scenario scenario = test::single_vehicle_scenario();
  const double surge_n = 20.0;
  World world(scenario, test::free_vehicles());
  const ThrusterAllocator allocator(scenario.vehicles.thrusters);
  Vector6d tau = Vector6d::Zero();
  tau[0] = surge_n;
  const ThrustAllocation allocation = allocator.allocate(tau);
  ASSERT_FALSE(allocation.saturated);
  world.set_thrust_commands(0, allocation.thrusts_n);
  const int steps = static_cast<int>(std::lround(120.0 / world.substep_s()));
  world.step(steps);
  const Eigen::Isometry3d X_W_V = world.X_W_V(0);
  const double speed_mps = (X_W_V.linear().transpose() * world.v_W_V(0)).x();

  // Prediction: the hull's surge damping plus each link's drag at the initial posture, for a
  // translation along x_V: F = (D_l + D_q·u)·u + Σ_links Σ_k D_q,k·|u·c_k|·u·c_k², with c_k the
  // components of x_V along the link's principal axes.
  const VehiclesConfig& v = scenario.vehicles;
  const ArmKinematics kinematics(v.arm);
  const auto X_B_L = kinematics.link_poses(default_posture());
  const Eigen::Isometry3d X_V_B = to_isometry(v.arm.mount);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> links;  // (c, D_q)
  for (int i = 0; i < 7; ++i) {
    const BodyGeometry link = arm_link_geometry(v.arm, i);
    const Eigen::Matrix3d R_V_C =
        (X_V_B * X_B_L[static_cast<std::size_t>(i)] * link.X_L_C).linear();
    const BodyDamping d = link_damping(link, LinkDragConfig{}, scenario.ocean.density_kg_m3);
    links.emplace_back(R_V_C.transpose() * Eigen::Vector3d::UnitX(), d.quadratic.head<3>());
  }
  auto drag = [&](double u) {
    double f = (v.hydrodynamics.linear_damping[0] + v.hydrodynamics.quadratic_damping[0] * u) * u;
    for (const auto& [c, Dq] : links) {
      for (int k = 0; k < 3; ++k) f += Dq[k] * std::abs(u * c[k]) * u * c[k] * c[k];
    }
    return f;
  };
  double lo = 0.0;
  double hi = 5.0;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (drag(mid) < surge_n ? lo : hi) = mid;
  }
  const double predicted_mps = 0.5 * (lo + hi);
  const double pitch_rad = std::asin(-X_W_V.linear()(2, 0));
  std::printf("surge %.1f N: speed %.5f m/s, predicted %.5f m/s (pitch %.4f rad)\n", surge_n,
              speed_mps, predicted_mps, pitch_rad);
  EXPECT_NEAR(speed_mps, predicted_mps, 0.02 * predicted_mps);
}

// Damping acts on the velocity relative to the current: a neutral vehicle left in a uniform
// current ends up drifting with it.
TEST_F(WorldHydrostaticsTest, NeutralVehicleDriftsWithTheCurrent) {
  const Scenario scenario = test::single_vehicle_scenario({"ocean.current_mps=[0.2, -0.1, 0.0]"});
  World world(scenario, test::free_vehicles());
  world.step(static_cast<int>(std::lround(120.0 / world.substep_s())));
  const Eigen::Vector3d v_W = world.v_W_V(0);
  std::printf("after 120 s in a (0.2, -0.1, 0) m/s current: v_W (%.5f, %.5f, %.5f) m/s\n", v_W.x(),
              v_W.y(), v_W.z());
  EXPECT_NEAR(v_W.x(), 0.2, 2e-3);
  EXPECT_NEAR(v_W.y(), -0.1, 2e-3);
  EXPECT_NEAR(v_W.z(), 0.0, 2e-3);
}

TEST_F(WorldHydrostaticsTest, OptionsThatDoNotMatchTheScenarioAreRefused) {
  const Scenario scenario = test::single_vehicle_scenario();
  WorldOptions two_postures = test::free_vehicles();
  two_postures.q0 = {default_posture(), default_posture()};
  EXPECT_THROW(World(scenario, two_postures), std::invalid_argument);
  WorldOptions no_poses = test::free_vehicles();
  no_poses.X_W_V0 = {Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  EXPECT_THROW(World(scenario, no_poses), std::invalid_argument);
  World world(scenario, test::free_vehicles());
  EXPECT_THROW(world.set_thrust_commands(0, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(world.set_thrust_commands(1, Eigen::VectorXd::Zero(8)), std::out_of_range);
  EXPECT_THROW(world.X_W_obj(), std::logic_error);
}

}  // namespace
}  // namespace shoal::physics
