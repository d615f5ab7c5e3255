#include "shoal/common/track_frame.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shoal/common/scenario.hpp"

namespace shoal {

TrackFrame::TrackFrame(const TrackConfig& track) {
  for (std::size_t i = 0; i + 1 < track.waypoints_m.size(); ++i) {
    const Eigen::Vector2d leg = track.waypoints_m[i + 1] - track.waypoints_m[i];
    const double length = leg.norm();
    if (length == 0.0) continue;
    legs_.push_back({track.waypoints_m[i], leg / length, length, length_m_});
    length_m_ += length;
  }
  if (legs_.empty()) legs_.push_back({Eigen::Vector2d::Zero(), Eigen::Vector2d::UnitX(), 1.0, 0.0});
}

TrackPoint TrackFrame::project(const Eigen::Vector2d& p_W) const {
  double best_distance = std::numeric_limits<double>::infinity();
  TrackPoint best;
  const std::size_t last = legs_.size() - 1;
  for (std::size_t i = 0; i < legs_.size(); ++i) {
    const Leg& leg = legs_[i];
    const Eigen::Vector2d r = p_W - leg.start;
    double t = r.dot(leg.direction);
    if (i > 0) t = std::max(t, 0.0);
    if (i < last) t = std::min(t, leg.length_m);
    const Eigen::Vector2d off = r - t * leg.direction;
    const double distance = off.norm();
    if (distance < best_distance - 1e-12) {
      best_distance = distance;
      const double side = leg.direction.x() * r.y() - leg.direction.y() * r.x();  // > 0: starboard
      best = {leg.s0_m + t, distance > 0.0 ? std::copysign(distance, side) : 0.0};
    }
  }
  return best;
}

Eigen::Vector2d TrackFrame::point_at(double s_m) const {
  for (std::size_t i = 0; i < legs_.size(); ++i) {
    const Leg& leg = legs_[i];
    if (s_m <= leg.s0_m + leg.length_m || i + 1 == legs_.size()) {
      return leg.start + (s_m - leg.s0_m) * leg.direction;  // the first and last legs extend
    }
  }
  return legs_.back().start;  // unreachable: the last leg takes every s beyond it
}

Eigen::Vector2d TrackFrame::direction_at(double s_m, double lookahead_m) const {
  const Eigen::Vector2d chord = point_at(s_m + lookahead_m) - point_at(s_m);
  const double n = chord.norm();
  if (n > 1e-9) return chord / n;
  return legs_.back().direction;
}

}  // namespace shoal
