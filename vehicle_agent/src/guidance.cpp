#include "shoal/vehicle/guidance.hpp"

#include <algorithm>

namespace shoal::vehicle {

GuidanceController::GuidanceController(const GuidanceConfig& config) : config_(config) {}

Eigen::Vector3d GuidanceController::reference_velocity(const Eigen::Vector3d& f_W, const Eigen::Vector3d& v_W_Gd,
                                                       double depth_error_m, bool* speed_limited) const {
  const double c = config_.speed_per_force_mps_per_n;
  const Eigen::Vector3d v_ff = config_.feed_forward_gd ? v_W_Gd : Eigen::Vector3d::Zero();
  Eigen::Vector3d v(v_ff.x() + c * f_W.x(), v_ff.y() + c * f_W.y(), 0.0);
  const double speed = v.norm();
  const bool limited = speed > config_.max_speed_mps;
  if (limited) v *= config_.max_speed_mps / speed;  // the direction survives
  if (speed_limited) *speed_limited = limited;
  v.z() = std::clamp(config_.depth_gain_per_s * depth_error_m, -config_.max_depth_speed_mps,
                     config_.max_depth_speed_mps);
  return v;
}

GuidanceCommand GuidanceController::step(const GuidanceInputs& in, bool previous_saturated) {
  GuidanceCommand out;
  out.v_ref_W = reference_velocity(in.f_W, in.v_W_Gd, in.depth_ref_m - in.depth_m, &out.speed_limited);
  if (in.v_ref_horizontal_W) {
    // Limited by the transport controller already (the object's translation; the formation's
    // turn adds to it): a second cut here would break the rigid body's velocity field.
    out.v_ref_W.head<2>() = in.v_ref_horizontal_W->head<2>();
    out.speed_limited = false;
  }
  const Eigen::Vector3d error = out.v_ref_W - in.v_W;
  if (previous_saturated) {
    out.integral_held = true;
  } else {
    Eigen::Vector3d next = integral_m_ + error * in.dt_s;
    if (in.v_ref_horizontal_W) next.head<2>().setZero();
    integral_m_ = next.cwiseMax(-config_.integral_limit_m).cwiseMin(config_.integral_limit_m);
    out.integral_held = integral_m_ != next;
  }
  out.f_cmd_W = config_.velocity_gain_n_s_per_m * error + config_.integral_gain_n_per_m * integral_m_;
  return out;
}

}  // namespace shoal::vehicle
