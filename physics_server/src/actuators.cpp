#include "shoal/physics_server/actuators.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shoal::physics {

ThrusterBank::ThrusterBank(const ThrustersConfig& thrusters)
    : H_(thruster_matrix(thrusters.layout)),
      max_thrust_n_(thrusters.max_thrust_n),
      time_constant_s_(thrusters.time_constant_s),
      command_(Eigen::VectorXd::Zero(H_.cols())),
      thrusts_(Eigen::VectorXd::Zero(H_.cols())) {}

void ThrusterBank::command(const Eigen::VectorXd& thrusts_n) {
  if (thrusts_n.size() != H_.cols() || !thrusts_n.allFinite()) {
    throw std::invalid_argument("ThrusterBank::command: expected " + std::to_string(H_.cols()) +
                                " finite thrusts");
  }
  command_ = thrusts_n.cwiseMax(-max_thrust_n_).cwiseMin(max_thrust_n_);
}

void ThrusterBank::advance(double h_s) {
  const double blend = time_constant_s_ > 0.0 ? 1.0 - std::exp(-h_s / time_constant_s_) : 1.0;
  thrusts_ += blend * (command_ - thrusts_);
}

JointImpedance::JointImpedance(const ArmConfig& arm, const Vector7d& q0_rad)
    : stiffness_(joint_drive_gains(arm).stiffness_nm_per_rad),
      damping_(joint_drive_gains(arm).damping_nms_per_rad),
      max_torque_(arm.max_joint_torque_nm),
      max_speed_(arm.max_joint_speed_dps * std::numbers::pi / 180.0),
      lower_(arm.joint_lower_deg * std::numbers::pi / 180.0),
      upper_(arm.joint_upper_deg * std::numbers::pi / 180.0),
      q_ref_(q0_rad) {}

void JointImpedance::command(const Vector7d& qdot_radps) {
  if (!qdot_radps.allFinite()) {
    throw std::invalid_argument("JointImpedance::command: non-finite joint velocity");
  }
  qdot_ref_ = qdot_radps.cwiseMax(-max_speed_).cwiseMin(max_speed_);
}

void JointImpedance::advance(double h_s) {
  const Vector7d next = q_ref_ + qdot_ref_ * h_s;
  for (int j = 0; j < 7; ++j) {
    // A reference reaching a limit stops there; one already outside may only come back.
    if (next[j] > upper_[j]) {
      q_ref_[j] = q_ref_[j] > upper_[j] ? std::min(q_ref_[j], next[j]) : upper_[j];
    } else if (next[j] < lower_[j]) {
      q_ref_[j] = q_ref_[j] < lower_[j] ? std::max(q_ref_[j], next[j]) : lower_[j];
    } else {
      q_ref_[j] = next[j];
    }
  }
}

Vector7d JointImpedance::torques(const Vector7d& q, const Vector7d& qdot, const Vector7d& inertia,
                                 const Vector7d& external_load, double h_s) const {
  Vector7d tau;
  for (int j = 0; j < 7; ++j) {
    const double explicit_tau =
        stiffness_ * (q_ref_[j] - q[j] - h_s * qdot[j]) + damping_ * (qdot_ref_[j] - qdot[j]);
    const double c_over_I = (stiffness_ * h_s * h_s + damping_ * h_s) / inertia[j];
    const double implicit_tau = (explicit_tau - c_over_I * external_load[j]) / (1.0 + c_over_I);
    tau[j] = std::clamp(implicit_tau, -max_torque_, max_torque_);
  }
  return tau;
}

}  // namespace shoal::physics
