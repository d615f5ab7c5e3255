#include "shoal/vehicle/transport.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "shoal/common/frames.hpp"

namespace shoal::vehicle {
namespace {

double heading_of(const Eigen::Vector2d& d) { return std::atan2(d.y(), d.x()); }

// [m] a sensed point this close to a latched obstacle's last one is that obstacle: the nearest
// point of a sphere moves over its surface as the swarm passes, by up to its diameter.
constexpr double kAssociation_m = 3.0;

// [s] the longest interval one fix's error is counted for (after a long silence the error of one
// fix stands for no more than this).
constexpr double kMaxFixInterval_s = 30.0;

Eigen::Vector3d horizontal(const Eigen::Vector2d& v) { return Eigen::Vector3d(v.x(), v.y(), 0.0); }

}  // namespace

Eigen::Vector3d TransportCommand::velocity_at(const Eigen::Vector3d& p_W, const Eigen::Vector3d& p_W_obj) const {
  const Eigen::Vector3d r = p_W - p_W_obj;
  return v_W_obj + yaw_rate_radps * Eigen::Vector3d(-r.y(), r.x(), 0.0);  // ω ẑ × r, z down
}

TransportGuidance::TransportGuidance(const Scenario& scenario, int vehicle_index)
    : config_(scenario.control.transport),
      track_(scenario.track),
      obstacle_(scenario.potentials.d_o, scenario.potentials.k_o),
      speed_per_force_(scenario.control.guidance.speed_per_force_mps_per_n),
      max_speed_mps_(scenario.control.guidance.max_speed_mps),
      half_size_obj_(scenario.object.size_m / 2.0),
      hull_radius_m_(scenario.vehicles.hull.size_m.norm() / 2.0 + scenario.control.transport.envelope_margin_m),
      initial_heading_rad_(initial_heading_rad(scenario.track)),
      yaw_ref_rad_(initial_heading_rad_),
      vehicle_index_(vehicle_index),
      vehicle_count_(scenario.vehicles.count) {
  if (vehicle_index < 0 || vehicle_index >= scenario.vehicles.count) {
    throw std::invalid_argument("TransportGuidance: vehicle index " + std::to_string(vehicle_index) + " not in [0, " +
                                std::to_string(scenario.vehicles.count) + ")");
  }
}

void TransportGuidance::hear_side(int peer_index, const SideAnnouncement& announcement) {
  if (peer_index < 0 || peer_index >= vehicle_count_ || peer_index == vehicle_index_ || announcement.ordinal < 0 || announcement.ordinal > 1) {
    throw std::invalid_argument("TransportGuidance: announcement of peer " + std::to_string(peer_index) +
                                ", ordinal " + std::to_string(announcement.ordinal));
  }
  if (!config_.side_agreement || peer_index > vehicle_index_) return;
  std::optional<Heard>& slot = heard_[static_cast<std::size_t>(announcement.ordinal)];
  if (slot && slot->peer < peer_index) return;
  slot = Heard{peer_index, announcement.side, steps_};
}

std::optional<SideAnnouncement> TransportGuidance::announcement() const {
  if (latched_.empty()) return std::nullopt;
  const LatchedObstacle& newest = latched_.back();
  return SideAnnouncement{newest.ordinal % 2, newest.side};
}

void TransportGuidance::resolve_sides() {
  const std::size_t n = latched_.size();
  for (std::size_t i = n >= 2 ? n - 2 : 0; i < n; ++i) {
    LatchedObstacle& o = latched_[i];
    const std::optional<Heard>& heard = heard_[static_cast<std::size_t>(o.ordinal % 2)];
    // An announcement for this ordinal (mod 2) heard before this vehicle latched the obstacle
    // before this one may be for the obstacle two back.
    const bool current = heard && (o.ordinal < 2 || heard->step >= latched_[i - 1].latched_step);
    o.side = current ? heard->side : o.own_side;
    o.agreed_with = current ? std::optional<int>(heard->peer) : std::nullopt;
  }
}

TransportGuidance::Envelope TransportGuidance::envelope(std::span<const Eigen::Vector3d> p_obj_vehicles) const {
  Envelope box{-half_size_obj_, half_size_obj_};
  for (const Eigen::Vector3d& p : p_obj_vehicles) {
    box.lo = box.lo.cwiseMin(p - Eigen::Vector3d::Constant(hull_radius_m_));
    box.hi = box.hi.cwiseMax(p + Eigen::Vector3d::Constant(hull_radius_m_));
  }
  return box;
}

Eigen::Vector3d TransportGuidance::envelope_force(const Envelope& box, const Eigen::Vector3d& p_W_obj,
                                                  const Eigen::Matrix3d& R_W_obj,
                                                  const Eigen::Vector3d& p_W_obs) const {
  const Eigen::Vector3d p_obj_obs = R_W_obj.transpose() * (p_W_obs - p_W_obj);
  Eigen::Vector3d d_obj = p_obj_obs.cwiseMax(box.lo).cwiseMin(box.hi) - p_obj_obs;  // obstacle → envelope
  if (d_obj.squaredNorm() == 0.0) {
    // Inside the envelope: push away from the point along the line to the envelope's centre, as
    // hard as eq. 9 pushes at its floor.
    d_obj = (0.5 * (box.lo + box.hi) - p_obj_obs);
    if (d_obj.squaredNorm() == 0.0) d_obj = Eigen::Vector3d::UnitX();
    d_obj *= kMinRepulsionDistance_m / d_obj.norm();
  }
  return obstacle_.force(R_W_obj * d_obj);  // eq. 9 on d = q − p_obs
}

const LatchedObstacle& TransportGuidance::latch(const Eigen::Vector2d& p_W_obs, const Eigen::Vector2d& p_W_obj,
                                                const Eigen::Vector2d& n_W) {
  LatchedObstacle* nearest = nullptr;
  double best = kAssociation_m;
  for (LatchedObstacle& o : latched_) {
    const double d = (o.p_W - p_W_obs).norm();
    if (d < best) {
      best = d;
      nearest = &o;
    }
  }
  if (nearest == nullptr) {
    // First sight: head-on within the band, else away from the side it lies on.
    const double lateral_m = (p_W_obs - p_W_obj).dot(n_W);
    LatchedObstacle o;
    o.p_W = p_W_obs;
    o.ordinal = static_cast<int>(latched_.size());
    o.latched_step = steps_;
    if (std::abs(lateral_m) <= config_.head_on_band_m) {
      // Head-on: the convention's side, or downstream in a strong cross-current (the shared
      // integral's force holds the swarm against the current's drag: the current pushes the
      // other way).
      const double across_n = config_.integral_gain_n_per_m_s * integral_m_s_.dot(n_W);
      if (std::abs(across_n) >= config_.head_on_current_n && across_n != 0.0) {
        o.side = across_n > 0.0 ? PassingSide::kPort : PassingSide::kStarboard;
      } else {
        o.side = config_.head_on_side;
      }
    } else {
      o.side = lateral_m > 0.0 ? PassingSide::kPort : PassingSide::kStarboard;
    }
    o.own_side = o.side;
    latched_.push_back(o);
    resolve_sides();
    return latched_.back();
  }
  nearest->p_W = p_W_obs;
  return *nearest;
}

void TransportGuidance::integrate_fix(const TransportInputs& in, bool avoiding) {
  if (!in.object_fix) return;
  const ObjectFix& fix = *in.object_fix;
  if (last_fix_t_s_ && fix.t_fix_s <= *last_fix_t_s_) return;
  const std::optional<double> previous = last_fix_t_s_;
  last_fix_t_s_ = fix.t_fix_s;
  if (!previous || config_.integral_gain_n_per_m_s == 0.0 || in.holding || avoiding) return;
  // The errors at t_fix: G_d then (the broadcast's, extrapolated back) and the object then.
  const Eigen::Vector3d p_W_Gd_fix = in.p_W_Gd - in.v_W_Gd * (in.t_s - fix.t_fix_s);
  const TrackPoint at = track_.project(fix.p_W_obj.head<2>());
  const double along_m = track_.project(p_W_Gd_fix.head<2>()).s_m + along_offset_m_ - at.s_m;
  const Eigen::Vector2d t = track_.direction_at(at.s_m, config_.lookahead_m);
  Eigen::Vector2d error_W = along_m * t - at.e_m * starboard_of(t);
  // A large error (a strong current's offset, a lag to catch up) is summed at the zone's size:
  // the integral still grows, at a bounded rate.
  const double error_m = error_W.norm();
  if (error_m > config_.integral_zone_m) error_W *= config_.integral_zone_m / error_m;
  const double dt = std::min(fix.t_fix_s - *previous, kMaxFixInterval_s);
  const double limit = config_.integral_limit_m_s;
  integral_m_s_ = (integral_m_s_ + error_W * dt).cwiseMax(-limit).cwiseMin(limit);
}

TransportCommand TransportGuidance::step(const TransportInputs& in) {
  const Eigen::Vector2d p_obj = in.p_W_obj.head<2>();
  ++steps_;
  resolve_sides();
  TransportCommand out;
  out.p_W_obj = in.p_W_obj;
  out.track = track_.project(p_obj);
  const double s_Gd = track_.project(in.p_W_Gd.head<2>()).s_m;
  const Eigen::Vector2d t = track_.direction_at(out.track.s_m, config_.lookahead_m);
  const Eigen::Vector2d n = starboard_of(t);
  if (!started_) {
    along_offset_m_ = out.track.s_m - s_Gd;  // the scenario's start: no error
    track_heading_rad_ = heading_of(t);
    started_ = true;
  }
  out.along_error_m = s_Gd + along_offset_m_ - out.track.s_m;
  // The integral turns with the track: what it holds is mostly the swarm's own drag along the
  // track, which turns with it (a current's share, fixed in W, is learnt again after a turn).
  const double turn_rad = wrap_pi(heading_of(t) - track_heading_rad_);
  if (turn_rad != 0.0) {
    integral_m_s_ = Eigen::Rotation2Dd(turn_rad) * integral_m_s_;
    track_heading_rad_ = heading_of(t);
  }

  // Avoidance on the envelope, with the rotational part towards each obstacle's side.
  if (config_.object_avoidance) {
    const Envelope box = envelope(in.p_obj_vehicles);
    for (const Eigen::Vector3d& p_obs : in.p_W_obstacles) {
      Eigen::Vector3d f = envelope_force(box, in.p_W_obj, in.R_W_obj, p_obs);
      const LatchedObstacle& o = latch(p_obs.head<2>(), p_obj, n);
      const double braking_n = -f.head<2>().dot(t);
      if (braking_n > 0.0) {
        const double sign = o.side == PassingSide::kStarboard ? 1.0 : -1.0;
        f += horizontal(sign * config_.circulation * braking_n * n);
      }
      out.f_obstacle_W += f;
    }
  }

  // The formation's heading first: its turn takes its share of the speed limit.
  const double psi_obj = std::atan2(in.R_W_obj(1, 0), in.R_W_obj(0, 0));
  if (config_.follow_track_heading) {
    const double rate = std::clamp(config_.heading_gain_per_s * wrap_pi(heading_of(t) - yaw_ref_rad_),
                                   -config_.max_yaw_rate_radps, config_.max_yaw_rate_radps);
    yaw_ref_rad_ = wrap_pi(yaw_ref_rad_ + rate * in.dt_s);
    out.yaw_rate_radps = std::clamp(rate + config_.heading_gain_per_s * wrap_pi(yaw_ref_rad_ - psi_obj),
                                    -2.0 * config_.max_yaw_rate_radps, 2.0 * config_.max_yaw_rate_radps);
  }

  // Track keeping: the object's velocity reference. The integral learns the current in free water
  // only: not while an obstacle pushes (eq. 9 on the envelope is non-zero).
  integrate_fix(in, out.f_obstacle_W.squaredNorm() > 0.0);
  const double speed = in.v_W_Gd.head<2>().norm();
  Eigen::Vector2d v = (speed + config_.along_track_gain_per_s * out.along_error_m) * t -
                      config_.cross_track_gain_per_s * out.track.e_m * n +
                      speed_per_force_ * out.f_obstacle_W.head<2>();
  // Every vehicle's reference, v + ω × r, stays within the guidance speed limit.
  double reach_m = 0.0;
  for (const Eigen::Vector3d& p : in.p_obj_vehicles) reach_m = std::max(reach_m, p.head<2>().norm());
  const double limit = std::max(0.0, max_speed_mps_ - std::abs(out.yaw_rate_radps) * reach_m);
  const double norm = v.norm();
  out.speed_limited = norm > limit;
  if (out.speed_limited) v *= limit / norm;
  out.v_W_obj = horizontal(v);
  out.f_shared_W = horizontal(config_.integral_gain_n_per_m_s * integral_m_s_);
  out.yaw_ref_rad = yaw_ref_rad_;
  return out;
}

}  // namespace shoal::vehicle
