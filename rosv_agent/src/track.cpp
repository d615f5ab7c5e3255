#include "shoal/rosv/track.hpp"

#include <algorithm>
#include <cmath>

namespace shoal::rosv {

TrackReference track_reference(const TrackConfig& track, double t_s) {
  const std::vector<Eigen::Vector2d>& waypoints = track.waypoints_m;
  const auto on_surface = [](const Eigen::Vector2d& p) {
    return Eigen::Vector3d(p.x(), p.y(), 0.0);
  };
  const auto heading_of = [](const Eigen::Vector2d& leg) { return std::atan2(leg.y(), leg.x()); };

  // Walk the legs until the distance travelled so far falls inside one.
  double remaining_m = track.speed_mps * std::max(0.0, t_s);
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Eigen::Vector2d leg = waypoints[i + 1] - waypoints[i];
    const double length_m = leg.norm();
    if (remaining_m < length_m) {
      const Eigen::Vector2d direction = leg / length_m;
      TrackReference ref;
      ref.p_W = on_surface(waypoints[i] + remaining_m * direction);
      ref.v_W = on_surface(track.speed_mps * direction);
      ref.heading_rad = heading_of(leg);
      ref.leg = i;
      return ref;
    }
    remaining_m -= length_m;
  }

  // Past the last waypoint: hold it, facing along the last leg.
  TrackReference ref;
  ref.p_W = on_surface(waypoints.back());
  ref.leg = waypoints.size() - 2;
  ref.heading_rad = heading_of(waypoints.back() - waypoints[waypoints.size() - 2]);
  ref.finished = true;
  return ref;
}

}  // namespace shoal::rosv
