// Guidance (control.mode: guidance, issue 11): the reference velocity from the potential force,
// its speed limits, and the PI tracking of it on a point mass with drag and a steady load, with
// the integral frozen while the wrench is saturated and held inside its bound.
#include "shoal/vehicle/guidance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

using Eigen::Vector3d;

GuidanceConfig config() {
  GuidanceConfig c;  // the scenario defaults
  return c;
}

TEST(GuidanceTest, ReferenceIsTheForceTimesTheScaleBelowTheLimit) {
  const GuidanceController g(config());
  bool limited = true;
  const Vector3d f(1.0, -2.0, 7.0);  // the vertical force is not guidance's: depth is held
  const Vector3d v = g.reference_velocity(f, Vector3d::Zero(), 0.0, &limited);
  EXPECT_FALSE(limited);
  EXPECT_NEAR(v.x(), config().speed_per_force_mps_per_n * 1.0, 1e-15);
  EXPECT_NEAR(v.y(), config().speed_per_force_mps_per_n * -2.0, 1e-15);
  EXPECT_EQ(v.z(), 0.0);
}

TEST(GuidanceTest, TheSideStepRuleGivesTheTrackSpeedAtHalfTheObjectWidthPlusEpsilon) {
  // eq. 9 with eq. 24's k_O = 10 N·m², d_O = 16 m at w_obj/2 + ε = 1.6 m: the default's rule.
  const double f_n = 10.0 * (1.0 / (1.6 * 1.6) - 1.0 / (16.0 * 16.0));
  EXPECT_NEAR(config().speed_per_force_mps_per_n * f_n, 0.15, 2e-4);
}

TEST(GuidanceTest, ALargeForceIsCutToTheSpeedLimitKeepingItsDirection) {
  const GuidanceController g(config());
  bool limited = false;
  const Vector3d f(300.0, 400.0, 0.0);
  const Vector3d v = g.reference_velocity(f, Vector3d::Zero(), 0.0, &limited);
  EXPECT_TRUE(limited);
  EXPECT_NEAR(v.head<2>().norm(), config().max_speed_mps, 1e-12);
  EXPECT_NEAR(v.y() / v.x(), 4.0 / 3.0, 1e-12);
}

TEST(GuidanceTest, GdsVelocityIsFedForwardSoAVehicleInsideTheSwarmSphereKeepsPace) {
  const GuidanceController g(config());
  const Vector3d v_Gd(0.15, 0.02, 0.0);
  const Vector3d v = g.reference_velocity(Vector3d::Zero(), v_Gd, 0.0);
  EXPECT_EQ(v, v_Gd);
  const Vector3d pushed = g.reference_velocity(Vector3d(0.0, -1.0, 0.0), v_Gd, 0.0);
  EXPECT_NEAR(pushed.y(), 0.02 - config().speed_per_force_mps_per_n, 1e-15);
}

TEST(GuidanceTest, WithoutTheFeedForwardAVehicleInsideTheSwarmSphereIsToldToStop) {
  GuidanceConfig c = config();
  c.feed_forward_gd = false;  // the paper's reading: eq. 1 alone leads the vehicles
  const GuidanceController g(c);
  const Vector3d v_Gd(0.15, 0.02, 0.0);
  EXPECT_EQ(g.reference_velocity(Vector3d::Zero(), v_Gd, 0.0), Vector3d::Zero());
  const Vector3d pulled = g.reference_velocity(Vector3d(2.0, -1.0, 0.0), v_Gd, 0.0);
  EXPECT_NEAR(pulled.x(), 2.0 * c.speed_per_force_mps_per_n, 1e-15);
  EXPECT_NEAR(pulled.y(), -1.0 * c.speed_per_force_mps_per_n, 1e-15);
}

TEST(GuidanceTest, DepthErrorSetsAVerticalSpeedWithinItsLimit) {
  const GuidanceController g(config());
  EXPECT_NEAR(g.reference_velocity(Vector3d::Zero(), Vector3d::Zero(), 0.25).z(), config().depth_gain_per_s * 0.25, 1e-15);
  EXPECT_NEAR(g.reference_velocity(Vector3d::Zero(), Vector3d::Zero(), -5.0).z(), -config().max_depth_speed_mps, 1e-15);
}

// A point mass with linear and quadratic drag and a steady load (a share of the object's drag),
// tracked by the controller: the integral removes the steady error the P term leaves.
TEST(GuidanceTest, TracksAConstantReferenceAgainstDragAndALoad) {
  GuidanceController g(config());
  const double mass_kg = 350.0, linear = 20.0, quadratic = 150.0, load_n = -8.0, dt = 0.02;
  const Vector3d f_field(3.867, 0.0, 0.0);  // the force that asks for the track speed
  Vector3d v = Vector3d::Zero();
  double z = 10.0;
  for (int k = 0; k < 6000; ++k) {  // 120 s
    GuidanceInputs in;
    in.f_W = f_field;
    in.v_W = v;  // no G_d velocity: the field alone asks for the track speed
    in.depth_m = z;
    in.depth_ref_m = 10.0;
    in.dt_s = k == 0 ? 0.0 : dt;
    const GuidanceCommand c = g.step(in, false);
    Vector3d force = c.f_cmd_W;
    force.x() += load_n;
    const Vector3d drag = -(linear * v + quadratic * v.cwiseAbs().cwiseProduct(v));
    v += (force + drag) / mass_kg * dt;
    z += v.z() * dt;
  }
  EXPECT_NEAR(v.x(), config().speed_per_force_mps_per_n * 3.867, 1e-3);
  EXPECT_NEAR(v.y(), 0.0, 1e-9);
  EXPECT_NEAR(z, 10.0, 1e-6);
}

TEST(GuidanceTest, TheIntegralFreezesWhileSaturatedAndStaysInsideItsBound) {
  GuidanceController g(config());
  GuidanceInputs in;
  in.f_W = Vector3d(3.867, 0.0, 0.0);
  in.dt_s = 0.02;
  g.step(in, false);
  const Vector3d before = g.integral_m();
  EXPECT_GT(before.x(), 0.0);
  const GuidanceCommand frozen = g.step(in, true);
  EXPECT_TRUE(frozen.integral_held);
  EXPECT_EQ(g.integral_m(), before);
  // A reference the vehicle never reaches (it stands still): the integral stops at its bound.
  in.dt_s = 1.0;
  GuidanceCommand held;
  for (int k = 0; k < 100; ++k) held = g.step(in, false);
  EXPECT_TRUE(held.integral_held);
  EXPECT_DOUBLE_EQ(g.integral_m().x(), config().integral_limit_m);
  EXPECT_NEAR(held.f_cmd_W.x(),
              config().velocity_gain_n_s_per_m * config().speed_per_force_mps_per_n * 3.867 +
                  config().integral_gain_n_per_m * config().integral_limit_m,
              1e-9);
}

}  // namespace
}  // namespace shoal::vehicle
