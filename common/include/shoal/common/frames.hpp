#pragma once
// Frames (DESIGN.md, "Frames"): the one place where an attitude becomes a rotation and back.
// W is North-East-Down, body frames SNAME (x forward, y starboard, z down): V a vehicle's, obj the
// object's, R the ROSV's. Attitudes are Fossen's zyx Euler angles, roll φ about x,
// pitch θ about y, yaw ψ about z, as the scenario's poses (`rpy_deg`) and the IMU give them:
//   R_W_V = Rz(ψ)·Ry(θ)·Rx(φ)
// A pure module: Eigen only.
#include <Eigen/Geometry>

namespace shoal {

struct TrackConfig;

// R = Rz(rpy.z)·Ry(rpy.y)·Rx(rpy.x), angles in rad.
Eigen::Matrix3d rotation_zyx(const Eigen::Vector3d& rpy_rad);

// The inverse of rotation_zyx: (roll, pitch, yaw) in rad, pitch in [−π/2, π/2], roll and yaw in
// (−π, π].
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);

// The angle wrapped to [−π, π] (std::remainder by 2π: exact, so a wrapped difference of headings
// is the shortest turn between them).
double wrap_pi(double angle_rad);

// A rotation about z (down) by `yaw_rad`: a level body's attitude.
Eigen::Matrix3d rotation_z(double yaw_rad);

// R_W_track: level, x along the track's first leg. The object's and G_d's frame at t = 0, and the
// frame in which the swarm's start formation is laid out.
Eigen::Matrix3d R_W_track(const TrackConfig& track);

}  // namespace shoal
