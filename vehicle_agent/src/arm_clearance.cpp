#include "shoal/vehicle/arm_clearance.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace shoal::vehicle {
namespace {

// Golden-section steps on a segment: the minimum's parameter to 0.618^32 ≈ 2e-7 of its length.
constexpr int kGoldenSteps = 32;
constexpr double kGolden = 0.6180339887498949;  // (√5 − 1)/2

// The smallest box distance along the segment A + t·(B − A), t in [0, 1], and where. The signed
// distance to a convex body is convex along a line, so golden-section search finds the minimum
// (the ends are checked too).
struct SegmentMinimum {
  double t = 0.0;
  BoxDistance at;
};
SegmentMinimum segment_minimum(const Eigen::Vector3d& A, const Eigen::Vector3d& B, const Eigen::Vector3d& h) {
  const Eigen::Vector3d D = B - A;
  const auto f = [&](double t) { return box_signed_distance(A + t * D, h).distance_m; };
  double lo = 0.0;
  double hi = 1.0;
  double x1 = hi - kGolden;
  double x2 = lo + kGolden;
  double f1 = f(x1);
  double f2 = f(x2);
  for (int i = 0; i < kGoldenSteps; ++i) {
    if (f1 < f2) {  // the minimum lies in [lo, x2]
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kGolden * (hi - lo);
      f1 = f(x1);
    } else {  // in [x1, hi]
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kGolden * (hi - lo);
      f2 = f(x2);
    }
  }
  double t = f1 < f2 ? x1 : x2;
  double best = std::min(f1, f2);
  for (const double end : {0.0, 1.0}) {
    if (const double value = f(end); value < best) {
      best = value;
      t = end;
    }
  }
  return {t, box_signed_distance(A + t * D, h)};
}

}  // namespace

BoxDistance box_signed_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& half_extents_m) {
  const Eigen::Vector3d excess = p.cwiseAbs() - half_extents_m;
  BoxDistance out;
  int axis = 0;
  const double deepest = excess.maxCoeff(&axis);
  if (deepest > 0.0) {  // outside: from the nearest point of the box
    const Eigen::Vector3d away = p - p.cwiseMax(-half_extents_m).cwiseMin(half_extents_m);
    out.distance_m = away.norm();
    out.normal = away / out.distance_m;
  } else {  // inside or on it: below the nearest face
    out.distance_m = deepest;
    out.normal[axis] = p[axis] < 0.0 ? -1.0 : 1.0;
  }
  return out;
}

ArmClearance::ArmClearance(const ArmConfig& arm, const Eigen::Vector3d& object_size_m, double activation_m,
                           double tick_s)
    : half_extents_m_(object_size_m / 2.0), radius_m_(arm.link_diameter_m / 2.0), activation_m_(activation_m) {
  if (!(std::isfinite(activation_m) && activation_m > 0.0 && std::isfinite(tick_s) && tick_s > 0.0)) {
    throw std::invalid_argument("ArmClearance: the activation distance and the tick must be positive");
  }
  if (arm.dh.size() != static_cast<std::size_t>(ArmKinematics::kJoints)) {
    throw std::invalid_argument("ArmClearance: the DH table needs 7 rows");
  }
  for (int i = 0; i < ArmKinematics::kJoints; ++i) {
    const DhRow& row = arm.dh[static_cast<std::size_t>(i)];
    // as physics_server arm_link_geometry decides: a DH offset makes a cylinder
    cylinder_[static_cast<std::size_t>(i)] = std::hypot(row.a_m, row.d_m) > 1e-9;
  }
  // The rules of the header: τ = max(D/K, tick); k = 1/(4τ); λ = k·d_a/ω_max.
  const JointDriveGains drives = joint_drive_gains(arm);
  lag_s_ = std::max(drives.damping_nms_per_rad / drives.stiffness_nm_per_rad, tick_s);
  rate_per_s_ = 1.0 / (4.0 * lag_s_);
  damping_m_per_rad_ = rate_per_s_ * activation_m_ / (arm.max_joint_speed_dps * std::numbers::pi / 180.0);
}

ArmClearance::Links ArmClearance::links(const std::array<Eigen::Isometry3d, ArmKinematics::kJoints>& X_B_L,
                                        const Eigen::Isometry3d& X_B_obj) const {
  const Eigen::Isometry3d X_obj_B = X_B_obj.inverse();
  Links out;
  Eigen::Vector3d p_obj_start = X_obj_B.translation();  // L0 = B
  for (int link = 1; link <= kLinks; ++link) {
    const Eigen::Vector3d p_obj_end = X_obj_B * X_B_L[static_cast<std::size_t>(link - 1)].translation();
    const SegmentMinimum found = cylinder_[static_cast<std::size_t>(link - 1)]
                                     ? segment_minimum(p_obj_start, p_obj_end, half_extents_m_)
                                     : SegmentMinimum{1.0, box_signed_distance(p_obj_end, half_extents_m_)};
    LinkClearance& c = out[static_cast<std::size_t>(link - 1)];
    c.distance_m = found.at.distance_m - radius_m_;
    c.link = link;
    c.p_B_point = X_B_obj * (p_obj_start + found.t * (p_obj_end - p_obj_start));
    c.n_B = X_B_obj.linear() * found.at.normal;
    // The point rides on its link: ∂d/∂q = n_Bᵀ·J_P, the box held in B (a minimum over the
    // segment moves with its point to first order, so t stays put).
    c.gradient = ArmKinematics::point_jacobian(X_B_L, link, c.p_B_point).transpose() * c.n_B;
    p_obj_start = p_obj_end;
  }
  return out;
}

Vector7d ArmClearance::velocity(const Links& links, const Matrix67d& J, const JacobianPseudoInverse& inverse,
                                const Vector7d& qdot_p) const {
  Matrix7d normal = Matrix7d::Zero();
  Vector7d rhs = Vector7d::Zero();
  bool active = false;
  std::optional<Matrix7d> P;  // the directions the damped inverse leaves free, once a link needs them
  for (const LinkClearance& c : links) {
    const double deficit_m = activation_m_ - c.distance_m;
    const double approach_mps = std::max(0.0, -c.gradient.dot(qdot_p));  // what the other tasks take
    const double depth_m = deficit_m + lag_s_ * approach_mps;  // into the zone one drive lag from now
    if (!(depth_m > 0.0)) continue;
    if (!P) P = Matrix7d(Matrix7d::Identity() - inverse.J_pinv * J);
    active = true;
    const double w = std::min(1.0, depth_m / activation_m_);
    const Vector7d a = *P * c.gradient;
    const double target = rate_per_s_ * std::max(0.0, deficit_m) + approach_mps;
    normal.noalias() += (w * w) * a * a.transpose();
    rhs.noalias() += (w * w * target) * a;
  }
  if (!active) return Vector7d::Zero();
  normal.diagonal().array() += damping_m_per_rad_ * damping_m_per_rad_;
  return normal.ldlt().solve(rhs);
}

}  // namespace shoal::vehicle
