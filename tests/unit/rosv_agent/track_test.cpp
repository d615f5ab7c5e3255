// The track reference the ROSV follows: along the waypoint polyline from the first waypoint
// at t = 0 at the track speed, holding the last waypoint after the end. Expected values are
// worked out by hand.
#include "shoal/rosv/track.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

namespace shoal::rosv {
namespace {

constexpr double kPi = 3.14159265358979323846;

class TrackTest : public shoal::test::ShoalTest {};

// (0,0) → (3,4) → (3,-1), 1 m/s: legs of 5 m each, the corner at 5 s, the end at 10 s.
TrackConfig zigzag() {
  TrackConfig track;
  track.waypoints_m = {{0, 0}, {3, 4}, {3, -1}};
  track.speed_mps = 1.0;
  return track;
}

TEST_F(TrackTest, StartsAtTheFirstWaypointAlongTheFirstLeg) {
  const TrackReference ref = track_reference(zigzag(), 0.0);
  EXPECT_EQ(ref.p_W, Eigen::Vector3d(0, 0, 0));
  EXPECT_LE((ref.v_W - Eigen::Vector3d(0.6, 0.8, 0)).norm(), 1e-15);
  EXPECT_NEAR(ref.heading_rad, std::atan2(4.0, 3.0), 1e-15);
  EXPECT_EQ(ref.leg, 0u);
  EXPECT_FALSE(ref.finished);
}

TEST_F(TrackTest, MovesAlongEachLegAtTheTrackSpeed) {
  const TrackReference first = track_reference(zigzag(), 2.5);
  EXPECT_LE((first.p_W - Eigen::Vector3d(1.5, 2.0, 0)).norm(), 1e-12);
  const TrackReference second = track_reference(zigzag(), 7.0);  // 2 m down the second leg
  EXPECT_LE((second.p_W - Eigen::Vector3d(3, 2, 0)).norm(), 1e-12);
  EXPECT_LE((second.v_W - Eigen::Vector3d(0, -1, 0)).norm(), 1e-15);
  EXPECT_NEAR(second.heading_rad, -kPi / 2, 1e-15);
  EXPECT_EQ(second.leg, 1u);
  // At the corner the second leg has begun.
  EXPECT_EQ(track_reference(zigzag(), 5.0).leg, 1u);
}

TEST_F(TrackTest, HoldsTheLastWaypointAfterTheEnd) {
  for (double t_s : {10.0, 11.0, 1e6}) {
    const TrackReference ref = track_reference(zigzag(), t_s);
    EXPECT_LE((ref.p_W - Eigen::Vector3d(3, -1, 0)).norm(), 1e-12) << t_s;
    EXPECT_EQ(ref.v_W, Eigen::Vector3d::Zero()) << t_s;
    EXPECT_NEAR(ref.heading_rad, -kPi / 2, 1e-15);
    EXPECT_EQ(ref.leg, 1u);
    EXPECT_TRUE(ref.finished);
  }
}

}  // namespace
}  // namespace shoal::rosv
