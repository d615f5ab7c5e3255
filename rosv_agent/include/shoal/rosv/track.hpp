#pragma once
// The scenario track as the ROSV follows it (DESIGN.md, "G_d": the ROSV leads along the
// track at the track speed). The reference point moves along the waypoint polyline from the
// first waypoint at t = 0 at track.speed_mps; after the last waypoint it stays there.
// Positions are on the surface (z = 0 in NED).
#include <Eigen/Core>

#include "shoal/common/scenario.hpp"

namespace shoal::rosv {

// Where the ROSV should be at a time, and how it should move there.
struct TrackReference {
  // [m] the along-track reference point in W; z = 0 (surface)
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  // [m/s] the track velocity in W: speed_mps along the current leg, zero past the end
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  // [rad] heading of the current leg (of the last leg past the end), atan2(east, north)
  double heading_rad = 0.0;
  // [1] index of the current leg (waypoints i → i+1); the last leg past the end
  std::size_t leg = 0;
  // past the last waypoint
  bool finished = false;
};

// The reference at t_s.
// @pre track is validated (>= 2 waypoints, consecutive ones distinct, speed_mps > 0); t_s >= 0.
TrackReference track_reference(const TrackConfig& track, double t_s);

}  // namespace shoal::rosv
