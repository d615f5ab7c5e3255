#include "shoal/vehicle/localisation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "shoal/common/frames.hpp"

namespace shoal::vehicle {
namespace {

void require_finite(bool finite, const char* what) {
  if (!finite) throw std::invalid_argument(std::string("localisation: ") + what + " is not finite");
}

bool is_rotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0.0;
}

// [m/s] velocity of G_d along the track's first leg (the ROSV follows the track; eq. 14).
Eigen::Vector3d track_velocity(const TrackConfig& track) {
  if (track.waypoints_m.size() < 2) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d leg = (track.waypoints_m[1] - track.waypoints_m[0]).normalized();
  return track.speed_mps * Eigen::Vector3d(leg.x(), leg.y(), 0.0);
}

}  // namespace

DistanceEstimator::DistanceEstimator(const Scenario& scenario, int self_index,
                                     LocalisationOptions options)
    : self_(self_index),
      reference_(scenario.vehicles.reference),
      options_(options),
      arm_(scenario.vehicles.arm),
      X_V_B_(to_isometry(scenario.vehicles.arm.mount)),
      X_CP_EE_(to_isometry(scenario.object.grasp)),
      v_W_track_(track_velocity(scenario.track)) {
  const int count = scenario.vehicles.count;
  if (self_index < 0 || self_index >= count) {
    throw std::invalid_argument("localisation: vehicle index " + std::to_string(self_index) +
                                " outside [0, " + std::to_string(count) + ")");
  }
  if (static_cast<int>(scenario.object.connection_points.size()) != count) {
    throw std::invalid_argument(
        "localisation: " + std::to_string(scenario.object.connection_points.size()) +
        " connection points for " + std::to_string(count) +
        " vehicles (a loaded scenario has one per vehicle)");
  }
  if (!(options.history_s > 0.0) || !std::isfinite(options.history_s)) {
    throw std::invalid_argument("localisation: history_s must be finite and > 0");
  }
  if (reference_ < 0 || reference_ >= count) {
    throw std::invalid_argument("localisation: reference vehicle outside [0, count)");
  }
  for (const PoseConfig& cp : scenario.object.connection_points)
    X_obj_CP_.push_back(to_isometry(cp));

  // The object at t = 0: level, x_obj along the track's first leg (scenario `object`).
  X_W_obj_initial_.linear() = R_W_track(scenario.track);
  X_W_obj_initial_.translation() = scenario.object.initial_position_m;

  G_d_ = GdMessage{EstimateSource::kScenario, initial_G_d(scenario), v_W_track_, 0.0};
  peers_.resize(static_cast<std::size_t>(count));
}

Eigen::Isometry3d DistanceEstimator::X_obj_V(int index, const Eigen::Isometry3d& X_B_EE) const {
  // eq. 10: connection point, grasp, arm by direct kinematics, mount.
  return X_obj_CP_[static_cast<std::size_t>(index)] * X_CP_EE_ * X_B_EE.inverse() *
         X_V_B_.inverse();
}

void DistanceEstimator::receive(int peer_index, const VehicleState& message) {
  if (peer_index < 0 || peer_index >= static_cast<int>(peers_.size()) || peer_index == self_) {
    throw std::invalid_argument("localisation: peer index " + std::to_string(peer_index) +
                                " is not another vehicle of the swarm");
  }
  require_finite(message.p_obj_V.allFinite() && std::isfinite(message.t_s), "VehicleState");
  std::optional<PeerMessage>& held = peers_[static_cast<std::size_t>(peer_index)];
  if (held && held->source == EstimateSource::kMessage && message.t_s <= held->t_s) {
    ++counters_.stale_peer_messages;
    return;
  }
  held = PeerMessage{EstimateSource::kMessage, message.p_obj_V, message.t_s};
}

void DistanceEstimator::receive(const RosvBroadcast& message) {
  require_finite(message.p_W_Gd.allFinite() && message.v_W_Gd.allFinite() &&
                     std::isfinite(message.t_s) && message.p_W_ref.allFinite() &&
                     std::isfinite(message.t_fix_s),
                 "RosvBroadcast");
  if (G_d_.source == EstimateSource::kScenario || message.t_s > G_d_.t_s) {
    G_d_ = GdMessage{EstimateSource::kMessage, message.p_W_Gd, message.v_W_Gd, message.t_s};
  } else {
    ++counters_.stale_broadcasts;
  }
  const double newest_fix_s =
      pending_fix_ ? pending_fix_->t_fix_s : held_fix_t_s_.value_or(-INFINITY);
  if ((held_fix_t_s_ || pending_fix_) && message.t_fix_s <= newest_fix_s) {
    ++counters_.stale_fixes;
    return;
  }
  pending_fix_ = Fix{message.p_W_ref, message.t_fix_s};
}

void DistanceEstimator::start(const OwnSensors& sensors, const Eigen::Isometry3d& X_B_EE,
                              const Eigen::Isometry3d& X_obj_Vi) {
  // The scenario's initial values (age 0 at t = 0): the own position from the object's
  // initial pose, and each peer in this vehicle's posture relative to its connection point.
  const Eigen::Vector3d p_obj_Vi = X_obj_Vi.translation();
  anchor_ = Anchor{EstimateSource::kScenario, 0.0, X_W_obj_initial_ * p_obj_Vi,
                   Eigen::Vector3d::Zero(), 0.0};
  for (int j = 0; j < static_cast<int>(peers_.size()); ++j) {
    std::optional<PeerMessage>& held = peers_[static_cast<std::size_t>(j)];
    if (j == self_ || held) continue;
    held = PeerMessage{EstimateSource::kScenario, X_obj_V(j, X_B_EE).translation(), 0.0};
  }
  last_v_W_ = sensors.R_W_V * sensors.v_V;
  started_ = true;
}

void DistanceEstimator::advance(const OwnSensors& sensors, const Eigen::Matrix3d& R_W_obj,
                                const Eigen::Vector3d& p_obj_Vi) {
  // DVL velocity over ground, rotated into W by the IMU attitude; trapezoidal integration.
  const Eigen::Vector3d v_W = sensors.R_W_V * sensors.v_V;
  HistorySample sample{sensors.t_s, Eigen::Vector3d::Zero(), Eigen::Quaterniond(R_W_obj), p_obj_Vi};
  if (history_.empty()) {
    history_.push_back(sample);
  } else if (sensors.t_s == history_.back().t_s) {
    sample.odometry_W = history_.back().odometry_W;
    history_.back() = sample;
  } else {
    const double dt_s = sensors.t_s - history_.back().t_s;
    sample.odometry_W = history_.back().odometry_W + 0.5 * (last_v_W_ + v_W) * dt_s;
    history_.push_back(sample);
  }
  last_v_W_ = v_W;
  // Keep one sample at or before the start of the kept span.
  while (history_.size() > 1 && history_[1].t_s <= sensors.t_s - options_.history_s) {
    history_.pop_front();
  }
}

std::optional<DistanceEstimator::HistorySample> DistanceEstimator::history_at(double t_s) const {
  if (history_.empty() || t_s < history_.front().t_s || t_s > history_.back().t_s) {
    return std::nullopt;
  }
  const auto after =
      std::lower_bound(history_.begin(), history_.end(), t_s,
                       [](const HistorySample& sample, double t) { return sample.t_s < t; });
  if (after->t_s == t_s || after == history_.begin()) return *after;
  const HistorySample& before = *(after - 1);
  const double s = (t_s - before.t_s) / (after->t_s - before.t_s);
  return HistorySample{t_s, before.odometry_W + s * (after->odometry_W - before.odometry_W),
                       before.q_W_obj.slerp(s, after->q_W_obj),
                       before.p_obj_V + s * (after->p_obj_V - before.p_obj_V)};
}

void DistanceEstimator::apply_pending_fix() {
  if (!pending_fix_) return;
  const Fix fix = *pending_fix_;
  if (fix.t_fix_s > history_.back().t_s) return;  // stamped ahead of now: wait for it
  pending_fix_.reset();
  const std::optional<HistorySample> at_fix = history_at(fix.t_fix_s);
  if (!at_fix) {
    ++counters_.fixes_outside_history;
    return;
  }
  // eq. 13 with the reference as i: p_W_Vi = p_W_ref − d_ref,i, d_ref,i by eqs. 11–12 at t_fix.
  Eigen::Vector3d p_obj_ref = at_fix->p_obj_V;
  double offset_age_s = 0.0;
  if (reference_ != self_) {
    const PeerMessage& ref = *peers_[static_cast<std::size_t>(reference_)];
    p_obj_ref = ref.p_obj_V;
    offset_age_s = std::abs(fix.t_fix_s - ref.t_s);
  }
  const Eigen::Vector3d d_ref_i_W = at_fix->q_W_obj * (p_obj_ref - at_fix->p_obj_V);
  anchor_ = Anchor{EstimateSource::kMessage, fix.t_fix_s, fix.p_W_ref - d_ref_i_W,
                   at_fix->odometry_W, offset_age_s};
  held_fix_t_s_ = fix.t_fix_s;
  object_fix_ = ObjectFix{fix.p_W_ref - at_fix->q_W_obj * p_obj_ref, fix.t_fix_s};
}

LocalisationEstimate DistanceEstimator::update(const OwnSensors& sensors) {
  require_finite(std::isfinite(sensors.t_s) && std::isfinite(sensors.imu_t_s) &&
                     std::isfinite(sensors.dvl_t_s) && std::isfinite(sensors.joints_t_s) &&
                     std::isfinite(sensors.obstacle_t_s),
                 "a sensor time");
  require_finite(sensors.v_V.allFinite(), "the DVL velocity");
  require_finite(sensors.q.allFinite(), "a joint angle");
  for (const Eigen::Vector3d& p : sensors.p_V_obs)
    require_finite(p.allFinite(), "an obstacle point");
  if (!is_rotation(sensors.R_W_V)) {
    throw std::invalid_argument("localisation: R_W_V is not a rotation matrix");
  }
  if (started_ && sensors.t_s < history_.back().t_s) {
    throw std::invalid_argument("localisation: update at t = " + std::to_string(sensors.t_s) +
                                " s before the previous one at " +
                                std::to_string(history_.back().t_s) + " s");
  }

  const double t = sensors.t_s;
  const double imu_age_s = t - sensors.imu_t_s;
  const double joints_age_s = t - sensors.joints_t_s;
  const double pose_age_s = std::max(imu_age_s, joints_age_s);

  // eq. 10, and R_W_obj = R_W_Vi · R_Vi_obj (eq. 12's rotation).
  const Eigen::Isometry3d X_B_EE = arm_.end_effector(sensors.q);
  const Eigen::Isometry3d X_obj_Vi = X_obj_V(self_, X_B_EE);
  const Eigen::Vector3d p_obj_Vi = X_obj_Vi.translation();
  const Eigen::Matrix3d R_W_obj = sensors.R_W_V * X_obj_Vi.linear().transpose();

  if (!started_) start(sensors, X_B_EE, X_obj_Vi);
  advance(sensors, R_W_obj, p_obj_Vi);
  apply_pending_fix();

  LocalisationEstimate out;
  out.t_s = t;
  out.X_obj_V = {X_obj_Vi, joints_age_s};
  out.R_W_obj = {R_W_obj, pose_age_s};

  // Own world position: the anchor carried to now by the odometry.
  out.p_W_V_source = anchor_.source;
  out.p_W_V = {anchor_.p_W_V + (history_.back().odometry_W - anchor_.odometry_W), t - anchor_.t_s};
  out.fix_offset_age_s = anchor_.offset_age_s;
  out.dvl_age_s = t - sensors.dvl_t_s;
  out.object_fix = object_fix_;

  // eq. 14: G_d extrapolated linearly from the latest broadcast.
  out.G_d_source = G_d_.source;
  out.p_W_Gd = {G_d_.p_W_Gd + G_d_.v_W_Gd * (t - G_d_.t_s), t - G_d_.t_s};
  out.v_W_Gd = G_d_.v_W_Gd;

  // eqs. 11–13 for every peer.
  for (int j = 0; j < static_cast<int>(peers_.size()); ++j) {
    if (j == self_) continue;
    const PeerMessage& peer = *peers_[static_cast<std::size_t>(j)];
    PeerEstimate estimate;
    estimate.index = j;
    estimate.source = peer.source;
    estimate.p_obj_V = {peer.p_obj_V, t - peer.t_s};
    estimate.d_W = {R_W_obj * (p_obj_Vi - peer.p_obj_V),
                    std::max(estimate.p_obj_V.age_s, pose_age_s)};
    estimate.p_W_V = {out.p_W_V.value - estimate.d_W.value,
                      std::max(out.p_W_V.age_s, estimate.d_W.age_s)};
    out.peers.push_back(estimate);
  }

  // eq. 15: p_B − p_EE = −R_W_V R_V_B p_B_EE(q).
  out.d_B_EE_W = {-sensors.R_W_V * X_V_B_.linear() * X_B_EE.translation(), pose_age_s};

  // eq. 16: p_W_V − p_W_obs = −R_W_V p_V_obs.
  const double obstacle_age_s = std::max(imu_age_s, t - sensors.obstacle_t_s);
  for (const Eigen::Vector3d& p_V_obs : sensors.p_V_obs) {
    out.d_obs_W.push_back({-sensors.R_W_V * p_V_obs, obstacle_age_s});
  }
  return out;
}

}  // namespace shoal::vehicle
