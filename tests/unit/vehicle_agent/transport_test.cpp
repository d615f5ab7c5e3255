// The transport controller (control.transport, issue 28): eq. 9 on the swarm's envelope, the
// passing side latched per obstacle, the rotational part that turns a head-on saddle into a side
// step, track keeping with the shared fix-based integral, and the formation's heading.
#include "shoal/vehicle/transport.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

using Eigen::Vector3d;

class TransportTest : public test::ShoalTest {
 protected:
  // paper.yaml's geometry: a 3 m × 2 m × 0.3 m object, four vehicles 0.95 m above its corners,
  // eq. 24's k_O = 10, d_O = 16, the track due north at 0.15 m/s.
  Scenario scenario_ = load_scenario_from_string(
      "name: transport-test\n"
      "control: {mode: guidance, transport: {enabled: true}}\n",
      "inline");
  std::vector<Vector3d> vehicles_{{1.5, 1.0, -1.1}, {1.5, -1.0, -1.1}, {-1.5, -1.0, -1.1}, {-1.5, 1.0, -1.1}};

  TransportInputs inputs(const Vector3d& p_W_obj, std::span<const Vector3d> obstacles = {}) const {
    TransportInputs in;
    in.t_s = 100.0;
    in.dt_s = 0.02;
    in.p_W_obj = p_W_obj;
    in.p_obj_vehicles = vehicles_;
    in.p_W_Gd = Vector3d(p_W_obj.x(), 0.0, 10.0);
    in.v_W_Gd = Vector3d(0.15, 0.0, 0.0);
    in.p_W_obstacles = obstacles;
    return in;
  }
};

TEST_F(TransportTest, TheEnvelopeHoldsTheObjectAndEveryHull) {
  const TransportGuidance g(scenario_, 0);
  const auto box = g.envelope(vehicles_);
  const double r = scenario_.vehicles.hull.size_m.norm() / 2.0;  // 0.539 m
  EXPECT_NEAR(box.hi.x(), 1.5 + r, 1e-12);
  EXPECT_NEAR(box.lo.y(), -1.0 - r, 1e-12);
  EXPECT_NEAR(box.lo.z(), -1.1 - r, 1e-12);
  EXPECT_NEAR(box.hi.z(), 0.15, 1e-12);  // the object's bottom face
}

TEST_F(TransportTest, Eq9IsTakenFromTheSensedPointToTheEnvelopesNearestPoint) {
  const TransportGuidance g(scenario_, 0);
  const auto box = g.envelope(vehicles_);
  // A point 2 m ahead of the envelope's front face, on the centre line at the object's depth.
  const Vector3d p_obs(box.hi.x() + 2.0, 0.0, 0.0);
  const Vector3d f = g.envelope_force(box, Vector3d::Zero(), Eigen::Matrix3d::Identity(), p_obs);
  const double expected = 10.0 * (1.0 / 4.0 - 1.0 / 256.0);  // k_O (1/d² − 1/d_O²)
  EXPECT_NEAR(f.x(), -expected, 1e-12);  // pushes the swarm back, away from the point
  EXPECT_NEAR(f.y(), 0.0, 1e-15);
  // Beyond d_O nothing.
  EXPECT_EQ(g.envelope_force(box, Vector3d::Zero(), Eigen::Matrix3d::Identity(), Vector3d(box.hi.x() + 16.5, 0, 0)),
            Vector3d::Zero());
}

TEST_F(TransportTest, AHeadOnObstacleIsASaddleWithoutTheRotationalPartAndASideStepWithIt) {
  const Vector3d p_obs(8.0, 0.0, 11.0);  // dead ahead of the object at (0, 0, 11)
  const std::vector<Vector3d> seen{p_obs};
  Scenario no_rotation = scenario_;
  no_rotation.control.transport.circulation = 0.0;
  TransportGuidance plain(no_rotation, 0);
  const TransportCommand saddle = plain.step(inputs(Vector3d(0.0, 0.0, 11.0), seen));
  EXPECT_LT(saddle.f_obstacle_W.x(), 0.0);
  EXPECT_NEAR(saddle.f_obstacle_W.y(), 0.0, 1e-12);  // nothing to choose a side by

  TransportGuidance rotated(scenario_, 0);
  const TransportCommand step = rotated.step(inputs(Vector3d(0.0, 0.0, 11.0), seen));
  EXPECT_NEAR(step.f_obstacle_W.x(), saddle.f_obstacle_W.x(), 1e-12);
  EXPECT_NEAR(step.f_obstacle_W.y(), -saddle.f_obstacle_W.x(), 1e-12);  // all the braking, to starboard
  ASSERT_EQ(rotated.latched().size(), 1u);
  EXPECT_EQ(rotated.latched()[0].side, PassingSide::kStarboard);  // rule 14
}

TEST_F(TransportTest, TheSideIsLatchedAtFirstSightAndKept) {
  const Vector3d object(0.0, 0.0, 11.0);
  // Within the head-on band (0.8 m) to starboard: still the convention's side.
  TransportGuidance near(scenario_, 0);
  const std::vector<Vector3d> inside{Vector3d(10.0, 0.7, 11.0)};
  near.step(inputs(object, inside));
  EXPECT_EQ(near.latched().at(0).side, PassingSide::kStarboard);
  // Beyond it: passed on the side away from it, and kept when later points cross the centre line.
  TransportGuidance far(scenario_, 0);
  const std::vector<Vector3d> outside{Vector3d(10.0, 0.9, 11.0)};
  far.step(inputs(object, outside));
  EXPECT_EQ(far.latched().at(0).side, PassingSide::kPort);
  const std::vector<Vector3d> moved{Vector3d(9.0, -0.5, 11.0)};  // the same sphere, seen again
  const TransportCommand later = far.step(inputs(object, moved));
  ASSERT_EQ(far.latched().size(), 1u);
  EXPECT_EQ(far.latched()[0].side, PassingSide::kPort);
  EXPECT_LT(later.f_obstacle_W.y(), 0.0);
  // A second obstacle far from the first is latched on its own.
  const std::vector<Vector3d> two{Vector3d(9.0, -0.5, 11.0), Vector3d(25.0, -3.0, 11.0)};
  far.step(inputs(object, two));
  ASSERT_EQ(far.latched().size(), 2u);
  EXPECT_EQ(far.latched()[1].side, PassingSide::kStarboard);
}

// side_agreement: a vehicle whose first sight fell on the other side of a threshold (here beyond
// the head-on band to starboard, so port) follows the lowest-numbered vehicle it hears, and
// announces what it follows, so the side of vehicle 0 is relayed down the numbers.
TEST_F(TransportTest, AVehicleThatLatchedTheOtherSideFollowsTheLowestNumberedVehicleItHears) {
  const Vector3d object(0.0, 0.0, 11.0);
  const std::vector<Vector3d> noisy{Vector3d(10.0, 0.9, 11.0)};  // just outside the band: port
  TransportGuidance v2(scenario_, 2);
  EXPECT_FALSE(v2.announcement());
  v2.step(inputs(object, noisy));
  ASSERT_EQ(v2.latched().size(), 1u);
  EXPECT_EQ(v2.latched()[0].own_side, PassingSide::kPort);
  EXPECT_EQ(v2.announcement()->side, PassingSide::kPort);
  // A higher-numbered peer does not move it; vehicle 1's starboard does, at the next step.
  v2.hear_side(3, SideAnnouncement{0, PassingSide::kStarboard});
  v2.step(inputs(object, noisy));
  EXPECT_EQ(v2.latched()[0].side, PassingSide::kPort);
  v2.hear_side(1, SideAnnouncement{0, PassingSide::kStarboard});
  const TransportCommand agreed = v2.step(inputs(object, noisy));
  EXPECT_EQ(v2.latched()[0].side, PassingSide::kStarboard);
  EXPECT_EQ(v2.latched()[0].agreed_with, 1);
  EXPECT_EQ(v2.latched()[0].own_side, PassingSide::kPort);
  EXPECT_EQ(v2.announcement()->side, PassingSide::kStarboard);  // relayed
  EXPECT_EQ(v2.announcement()->ordinal, 0);
  // The side step goes the agreed way (starboard is +y in NED).
  EXPECT_GT(agreed.f_obstacle_W.y(), 0.0);
  // Vehicle 0 outranks vehicle 1, whatever the order heard; vehicle 1 does not outrank vehicle 0.
  v2.hear_side(0, SideAnnouncement{0, PassingSide::kPort});
  v2.hear_side(1, SideAnnouncement{0, PassingSide::kStarboard});
  v2.step(inputs(object, noisy));
  EXPECT_EQ(v2.latched()[0].side, PassingSide::kPort);
  EXPECT_EQ(v2.latched()[0].agreed_with, 0);
  // An announcement heard before the vehicle sees the obstacle applies at its first sight.
  TransportGuidance v3(scenario_, 3);
  v3.hear_side(0, SideAnnouncement{0, PassingSide::kStarboard});
  v3.step(inputs(object, noisy));
  EXPECT_EQ(v3.latched()[0].side, PassingSide::kStarboard);
  // Vehicle 0 hears nobody below it: its own latch stands.
  TransportGuidance v0(scenario_, 0);
  v0.hear_side(1, SideAnnouncement{0, PassingSide::kStarboard});
  v0.step(inputs(object, noisy));
  EXPECT_EQ(v0.latched()[0].side, PassingSide::kPort);
  EXPECT_FALSE(v0.latched()[0].agreed_with);
  // Without side_agreement each keeps its own latch.
  Scenario alone = scenario_;
  alone.control.transport.side_agreement = false;
  TransportGuidance v1(alone, 1);
  v1.hear_side(0, SideAnnouncement{0, PassingSide::kStarboard});
  v1.step(inputs(object, noisy));
  EXPECT_EQ(v1.latched()[0].side, PassingSide::kPort);
  EXPECT_THROW(v1.hear_side(1, SideAnnouncement{0, PassingSide::kPort}), std::invalid_argument);
  EXPECT_THROW(v1.hear_side(4, SideAnnouncement{0, PassingSide::kPort}), std::invalid_argument);
  EXPECT_THROW(v1.hear_side(0, SideAnnouncement{2, PassingSide::kPort}), std::invalid_argument);
  EXPECT_THROW(TransportGuidance(scenario_, 4), std::invalid_argument);
}

// The ordinal travels mod 2: an announcement for ordinal 0 heard before this vehicle latched its
// second obstacle is for the first, not for the third.
TEST_F(TransportTest, AnAnnouncementTwoObstaclesOldIsNotTakenForTheNewest) {
  const Vector3d object(0.0, 0.0, 11.0);
  TransportGuidance v1(scenario_, 1);
  v1.hear_side(0, SideAnnouncement{0, PassingSide::kPort});
  const std::vector<Vector3d> first{Vector3d(10.0, 0.0, 11.0)};
  v1.step(inputs(object, first));
  EXPECT_EQ(v1.latched()[0].side, PassingSide::kPort);  // as vehicle 0 says
  const std::vector<Vector3d> second{Vector3d(30.0, 0.0, 11.0)};
  v1.step(inputs(object, second));
  ASSERT_EQ(v1.latched().size(), 2u);
  EXPECT_EQ(v1.latched()[1].side, PassingSide::kStarboard);  // rule 14, nothing heard for it
  const std::vector<Vector3d> third{Vector3d(50.0, 0.0, 11.0)};
  v1.step(inputs(object, third));
  ASSERT_EQ(v1.latched().size(), 3u);
  EXPECT_EQ(v1.latched()[2].side, PassingSide::kStarboard);  // the stale port is not its
  EXPECT_EQ(v1.latched()[0].side, PassingSide::kPort);       // the first keeps its agreed side
  v1.hear_side(0, SideAnnouncement{0, PassingSide::kPort});  // now for the third
  v1.step(inputs(object, third));
  EXPECT_EQ(v1.latched()[2].side, PassingSide::kPort);
}

TEST_F(TransportTest, AHeadOnObstacleIsPassedDownstreamInAStrongCrossCurrent) {
  // Learn a current from port (the swarm held 1 m to starboard, the integral pushing to port):
  // once its force across the track reaches head_on_current_n, the head-on side is downstream.
  TransportGuidance g(scenario_, 0);
  const TransportConfig& c = scenario_.control.transport;
  TransportInputs in = inputs(Vector3d(0.0, 1.0, 11.0));
  double t_fix = 0.0;
  while (std::abs(c.integral_gain_n_per_m_s * g.integral_m_s().y()) < c.head_on_current_n) {
    in.t_s = t_fix;
    in.object_fix = ObjectFix{Vector3d(0.0, 1.0, 11.0), t_fix};
    g.step(in);
    t_fix += 5.0;
    ASSERT_LT(t_fix, 1000.0);
  }
  EXPECT_LT(g.integral_m_s().y(), 0.0);  // the force holds the swarm against a push to starboard
  const std::vector<Vector3d> seen{Vector3d(10.0, 1.0, 11.0)};  // dead ahead of the object
  g.step(inputs(Vector3d(0.0, 1.0, 11.0), seen));
  EXPECT_EQ(g.latched().at(0).side, PassingSide::kStarboard);  // downstream: with the current
  // Below the threshold the convention stands, whatever the current.
  Scenario strict = scenario_;
  strict.control.transport.head_on_side = PassingSide::kPort;
  TransportGuidance calm(strict, 0);
  calm.step(inputs(Vector3d(0.0, 0.0, 11.0), seen));
  EXPECT_EQ(calm.latched().at(0).side, PassingSide::kPort);
}

TEST_F(TransportTest, EveryVehiclePushesTheSameWayFromItsOwnSonar) {
  // A sphere of 1 m radius on the track, 6 m ahead of the object's centre; each vehicle's sonar
  // reports the sphere's point nearest to itself, and each vehicle evaluates eq. 9 on the
  // envelope from that point alone.
  const Vector3d object(0.0, 0.0, 11.0);
  const Vector3d centre(6.0, 0.0, 11.0);
  for (const Vector3d& p_obj_V : vehicles_) {
    const Vector3d p_W_V = object + p_obj_V;
    const Vector3d nearest = centre + (p_W_V - centre).normalized();
    TransportGuidance g(scenario_, 0);
    const std::vector<Vector3d> seen{nearest};
    const TransportCommand c = g.step(inputs(object, seen));
    EXPECT_LT(c.f_obstacle_W.x(), 0.0);
    EXPECT_GT(c.f_obstacle_W.y(), 0.0) << "vehicle at " << p_obj_V.transpose();
    EXPECT_EQ(g.latched().at(0).side, PassingSide::kStarboard);
  }
}

TEST_F(TransportTest, TrackKeepingPullsTheObjectBackAndKeepsItsPlaceToGd) {
  TransportGuidance g(scenario_, 0);
  const TransportConfig& c = scenario_.control.transport;
  g.step(inputs(Vector3d(0.0, 0.0, 11.0)));  // the start: no error
  // 1 m to starboard and 2 m behind G_d.
  TransportInputs in = inputs(Vector3d(10.0, 1.0, 11.0));
  in.p_W_Gd.x() = 12.0;
  const TransportCommand cmd = g.step(in);
  EXPECT_DOUBLE_EQ(cmd.track.e_m, 1.0);
  EXPECT_DOUBLE_EQ(cmd.along_error_m, 2.0);
  EXPECT_NEAR(cmd.v_W_obj.x(), 0.15 + c.along_track_gain_per_s * 2.0, 1e-12);
  EXPECT_NEAR(cmd.v_W_obj.y(), -c.cross_track_gain_per_s * 1.0, 1e-12);
  EXPECT_FALSE(cmd.speed_limited);
  // Far behind: cut to the speed limit.
  in.p_W_Gd.x() = 40.0;
  EXPECT_TRUE(g.step(in).speed_limited);
}

TEST_F(TransportTest, TheIntegralSumsTheObjectsErrorAtNewFixesInFreeWaterAndNotInAHold) {
  TransportGuidance g(scenario_, 0);
  TransportInputs in = inputs(Vector3d(0.0, 0.5, 11.0));
  in.object_fix = ObjectFix{Vector3d(0.0, 0.5, 11.0), 95.0};
  g.step(in);  // the first fix only starts the count
  EXPECT_EQ(g.integral_m_s(), Eigen::Vector2d::Zero());
  in.object_fix = ObjectFix{Vector3d(0.0, 0.5, 11.0), 100.0};
  g.step(in);
  // G_d at t_fix: 0.15 m/s × 0 s back (t_s = t_fix) → along error 0; cross-track −0.5 m for 5 s.
  EXPECT_NEAR(g.integral_m_s().x(), 0.0, 1e-12);
  EXPECT_NEAR(g.integral_m_s().y(), -2.5, 1e-12);
  g.step(in);  // the same fix again: nothing more
  EXPECT_NEAR(g.integral_m_s().y(), -2.5, 1e-12);
  in.holding = true;
  in.object_fix = ObjectFix{Vector3d(0.0, 0.5, 11.0), 105.0};
  g.step(in);
  EXPECT_NEAR(g.integral_m_s().y(), -2.5, 1e-12);
  in.holding = false;
  in.t_s = 110.0;  // G_d at t_fix is then where the inputs put it: no along-track error
  in.object_fix = ObjectFix{Vector3d(0.0, 1.5, 11.0), 110.0};  // beyond the 1 m zone: summed at 1 m
  g.step(in);
  EXPECT_NEAR(g.integral_m_s().y(), -2.5 - 1.0 * 5.0, 1e-12);
  // While an obstacle pushes, nothing is summed.
  const std::vector<Vector3d> seen{Vector3d(5.0, 3.0, 11.0)};
  TransportInputs avoiding = inputs(Vector3d(0.0, 0.5, 11.0), seen);
  avoiding.t_s = 115.0;
  avoiding.object_fix = ObjectFix{Vector3d(0.0, 0.5, 11.0), 115.0};
  EXPECT_GT(g.step(avoiding).f_obstacle_W.norm(), 0.0);
  EXPECT_NEAR(g.integral_m_s().y(), -7.5, 1e-12);
  // It becomes a force on every vehicle alike, outside the speed limit of the reference.
  const TransportCommand cmd = g.step(inputs(Vector3d(0.0, 0.0, 11.0)));
  EXPECT_NEAR(cmd.f_shared_W.y(), scenario_.control.transport.integral_gain_n_per_m_s * -7.5, 1e-12);
  EXPECT_NEAR(cmd.v_W_obj.y(), 0.0, 1e-12);
}

TEST_F(TransportTest, TheIntegralTurnsWithTheTrack) {
  Scenario turned = scenario_;
  turned.track.waypoints_m = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(40.0, 0.0), Eigen::Vector2d(40.0, 40.0)};
  TransportGuidance g(turned, 0);
  // On the first leg, 0.5 m behind G_d for one 5 s fix interval: 2.5 m·s along +x (north).
  TransportInputs in = inputs(Vector3d(10.0, 0.0, 11.0));
  in.t_s = 95.0;
  in.object_fix = ObjectFix{Vector3d(10.0, 0.0, 11.0), 95.0};
  g.step(in);
  in.t_s = 100.0;
  in.p_W_Gd.x() = 10.5;
  in.object_fix = ObjectFix{Vector3d(10.0, 0.0, 11.0), 100.0};
  g.step(in);  // the start set the along-track offset at 0 m: now 0.5 m behind
  EXPECT_NEAR(g.integral_m_s().x(), 2.5, 1e-9);
  EXPECT_NEAR(g.integral_m_s().y(), 0.0, 1e-9);
  // On the second, eastbound leg: the same force now points east, along the new track.
  TransportInputs east = inputs(Vector3d(40.0, 10.0, 11.0));
  east.p_W_Gd = Vector3d(40.0, 10.0, 10.0);
  g.step(east);
  EXPECT_NEAR(g.integral_m_s().x(), 0.0, 1e-9);
  EXPECT_NEAR(g.integral_m_s().y(), 2.5, 1e-9);
}

TEST_F(TransportTest, TheFormationTurnsWithTheTrackAtItsRateLimitAndCarriesEveryVehicleRigidly) {
  Scenario turned = scenario_;
  turned.track.waypoints_m = {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(40.0, 0.0), Eigen::Vector2d(40.0, 40.0)};
  TransportGuidance g(turned, 0);
  const double max_rate = turned.control.transport.max_yaw_rate_radps;
  TransportInputs in = inputs(Vector3d(45.0, 5.0, 11.0));  // on the second, eastbound leg
  in.p_W_Gd = Vector3d(40.0, 5.0, 10.0);
  in.dt_s = 1.0;
  const TransportCommand first = g.step(in);
  EXPECT_NEAR(first.yaw_ref_rad, max_rate * 1.0, 1e-12);  // towards +90°, at the limit
  EXPECT_GT(first.yaw_rate_radps, 0.0);
  for (int i = 0; i < 300; ++i) g.step(in);  // 52 s at the limit, then k_ψ = 0.2 /s
  EXPECT_NEAR(g.step(in).yaw_ref_rad, M_PI / 2.0, 1e-9);
  // A rigid swarm's velocity at a point 1 m to starboard of the object turning at ω: v + ω ẑ × r.
  const Vector3d v = first.velocity_at(Vector3d(45.0, 6.0, 11.0), Vector3d(45.0, 5.0, 11.0));
  EXPECT_NEAR(v.x(), first.v_W_obj.x() - first.yaw_rate_radps, 1e-12);
  EXPECT_NEAR(v.y(), first.v_W_obj.y(), 1e-12);
}

}  // namespace
}  // namespace shoal::vehicle
