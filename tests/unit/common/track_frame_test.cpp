// The track as a moving frame (issue 28): along-track place and cross-track error with the
// report's convention (e > 0 to starboard), the legs extended beyond the ends, a corner taken by
// the nearer leg, and the chord direction that turns smoothly before a corner.
#include "shoal/common/track_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "shoal/common/scenario.hpp"

namespace shoal {
namespace {

TrackConfig track(std::vector<Eigen::Vector2d> waypoints) {
  TrackConfig t;
  t.waypoints_m = std::move(waypoints);
  return t;
}

TEST(TrackFrameTest, AStraightTrackGivesAlongAndCrossTrackWithStarboardPositive) {
  const TrackFrame frame(track({{0.0, 0.0}, {80.0, 0.0}}));  // due north
  const TrackPoint p = frame.project(Eigen::Vector2d(30.0, 1.5));  // 1.5 m east: starboard
  EXPECT_DOUBLE_EQ(p.s_m, 30.0);
  EXPECT_DOUBLE_EQ(p.e_m, 1.5);
  EXPECT_DOUBLE_EQ(frame.project(Eigen::Vector2d(30.0, -2.0)).e_m, -2.0);
  // The legs extend beyond both ends.
  EXPECT_DOUBLE_EQ(frame.project(Eigen::Vector2d(-5.0, 1.0)).s_m, -5.0);
  EXPECT_DOUBLE_EQ(frame.project(Eigen::Vector2d(90.0, 1.0)).s_m, 90.0);
  EXPECT_TRUE(frame.point_at(90.0).isApprox(Eigen::Vector2d(90.0, 0.0)));
  EXPECT_TRUE(starboard_of(Eigen::Vector2d::UnitX()).isApprox(Eigen::Vector2d::UnitY()));
}

TEST(TrackFrameTest, ACornerIsTakenByTheNearerLegAndTheChordTurnsBeforeIt) {
  const TrackFrame frame(track({{0.0, 0.0}, {40.0, 0.0}, {40.0, 40.0}}));  // north, then east
  EXPECT_DOUBLE_EQ(frame.length_m(), 80.0);
  // On the second leg, 2 m north of it: to port of an eastbound track.
  const TrackPoint p = frame.project(Eigen::Vector2d(42.0, 10.0));
  EXPECT_DOUBLE_EQ(p.s_m, 50.0);
  EXPECT_DOUBLE_EQ(p.e_m, -2.0);
  EXPECT_TRUE(frame.point_at(50.0).isApprox(Eigen::Vector2d(40.0, 10.0)));
  // Far from the corner the chord is the leg; across it, it points between the two legs.
  EXPECT_TRUE(frame.direction_at(10.0, 3.0).isApprox(Eigen::Vector2d::UnitX()));
  EXPECT_TRUE(frame.direction_at(50.0, 3.0).isApprox(Eigen::Vector2d::UnitY()));
  const Eigen::Vector2d at_corner = frame.direction_at(38.5, 3.0);  // 1.5 m before, 1.5 m after
  EXPECT_NEAR(std::atan2(at_corner.y(), at_corner.x()), M_PI / 4.0, 1e-12);
}

}  // namespace
}  // namespace shoal
