#include "shoal/common/frames.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "shoal/common/scenario.hpp"

namespace shoal {

Eigen::Matrix3d rotation_zyx(const Eigen::Vector3d& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(ψ)·Ry(θ)·Rx(φ): R(2,0) = −sin θ, R(2,1) = cos θ sin φ, R(1,0) = cos θ sin ψ.
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

double wrap_pi(double angle_rad) { return std::remainder(angle_rad, 2.0 * std::numbers::pi); }

Eigen::Matrix3d rotation_z(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Matrix3d R_W_track(const TrackConfig& track) { return rotation_z(initial_heading_rad(track)); }

}  // namespace shoal
