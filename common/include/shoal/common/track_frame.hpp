#pragma once
// The desired track as a frame that moves along it (issue 28, track keeping): a horizontal
// position's along-track coordinate s and signed cross-track distance e on the waypoint polyline,
// with the same convention as the report's metrics (deploy/report/geometry.py, Track): e > 0 to
// starboard, i.e. to the right looking along the track; the nearest segment gives (s, e); the
// first leg extends backwards beyond its start and the last one forwards beyond its end. A pure
// module: Eigen only.
#include <Eigen/Core>

#include <vector>

namespace shoal {

struct TrackConfig;

struct TrackPoint {
  double s_m = 0.0;  // [m] along-track coordinate from the first waypoint
  double e_m = 0.0;  // [m] cross-track distance, > 0 to starboard
};

class TrackFrame {
 public:
  // @pre track validated (>= 2 waypoints, consecutive ones distinct).
  explicit TrackFrame(const TrackConfig& track);

  // (s, e) of a horizontal position (north, east) in W.
  TrackPoint project(const Eigen::Vector2d& p_W) const;
  // The track's point at along-track coordinate s (beyond the ends: on the extended legs).
  Eigen::Vector2d point_at(double s_m) const;
  // The unit direction of the chord from s to s + lookahead_m: the leg's own direction away from
  // the corners, turning smoothly over lookahead_m before each (lookahead_m > 0).
  Eigen::Vector2d direction_at(double s_m, double lookahead_m) const;
  double length_m() const { return length_m_; }

 private:
  struct Leg {
    Eigen::Vector2d start;
    Eigen::Vector2d direction;  // unit
    double length_m;
    double s0_m;  // s at its start
  };
  std::vector<Leg> legs_;
  double length_m_ = 0.0;
};

// The starboard normal of a horizontal direction d (north, east): d turned +90° about down.
inline Eigen::Vector2d starboard_of(const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()); }

}  // namespace shoal
