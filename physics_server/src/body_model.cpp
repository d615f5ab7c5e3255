#include "shoal/physics_server/body_model.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "shoal/common/arm_kinematics.hpp"

namespace shoal::physics {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

Eigen::Vector3d box_inertia(double mass_kg, const Eigen::Vector3d& size_m) {
  const Eigen::Vector3d s2 = size_m.cwiseProduct(size_m);
  return mass_kg / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
}

// A rotation whose z column is the unit vector u (x column as close to x_L as possible).
Eigen::Matrix3d frame_with_z(const Eigen::Vector3d& u) {
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX().dot(u) * u;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY().dot(u) * u;
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = u.cross(x);
  R.col(2) = u;
  return R;
}

}  // namespace

BodyGeometry hull_geometry(const VehiclesConfig& vehicles) {
  BodyGeometry hull;
  hull.shape = BodyShape::kBox;
  hull.size_m = vehicles.hull.size_m;
  hull.mass_kg = vehicles.mass_kg;
  hull.inertia_C = box_inertia(hull.mass_kg, hull.size_m);
  hull.volume_m3 = hull.size_m.prod();
  return hull;
}

BodyGeometry object_geometry(const ObjectConfig& object) {
  BodyGeometry body;
  body.shape = BodyShape::kBox;
  body.size_m = object.size_m;
  body.mass_kg = object.mass_kg;
  body.inertia_C = box_inertia(body.mass_kg, body.size_m);
  body.volume_m3 = body.size_m.prod();
  return body;
}

BodyGeometry arm_link_geometry(const ArmConfig& arm, int index) {
  if (index < 0 || index >= 7 || arm.dh.size() != 7) {
    throw std::invalid_argument("arm_link_geometry: link index " + std::to_string(index) +
                                " outside [0, 7) or a DH table without 7 rows");
  }
  const DhRow& row = arm.dh[static_cast<std::size_t>(index)];
  const double alpha = row.alpha_deg * kDegToRad;
  // The origin of L_(i−1) seen from L_i: −(a, d·sin α, d·cos α), whatever q_i (it lies on z_(i−1)).
  const Eigen::Vector3d p_L_pivot =
      -Eigen::Vector3d(row.a_m, row.d_m * std::sin(alpha), row.d_m * std::cos(alpha));
  const double length = p_L_pivot.norm();
  const double r = arm.link_diameter_m / 2.0;
  BodyGeometry link;
  link.mass_kg = arm.link_masses_kg[index];
  if (length > 1e-9) {
    link.shape = BodyShape::kCylinder;
    link.size_m = Eigen::Vector3d(2.0 * r, 2.0 * r, length);
    link.X_L_C.linear() = frame_with_z(-p_L_pivot / length);
    link.X_L_C.translation() = p_L_pivot / 2.0;
    const double transverse = link.mass_kg * (3.0 * r * r + length * length) / 12.0;
    link.inertia_C = Eigen::Vector3d(transverse, transverse, link.mass_kg * r * r / 2.0);
    link.volume_m3 = std::numbers::pi * r * r * length;
  } else {
    link.shape = BodyShape::kSphere;
    link.size_m = Eigen::Vector3d::Constant(2.0 * r);
    link.inertia_C = Eigen::Vector3d::Constant(0.4 * link.mass_kg * r * r);
    link.volume_m3 = 4.0 / 3.0 * std::numbers::pi * r * r * r;
  }
  return link;
}

BodyDamping link_damping(const BodyGeometry& link, const LinkDragConfig& drag,
                         double density_kg_m3) {
  BodyDamping damping;
  const double r = link.size_m.x() / 2.0;
  const double end_area = std::numbers::pi * r * r;
  if (link.shape == BodyShape::kCylinder) {
    const double cross = 0.5 * density_kg_m3 * drag.cylinder_cross_cd * 2.0 * r * link.size_m.z();
    damping.quadratic.head<3>() =
        Eigen::Vector3d(cross, cross, 0.5 * density_kg_m3 * drag.cylinder_axial_cd * end_area);
  } else {
    damping.quadratic.head<3>().setConstant(0.5 * density_kg_m3 * drag.sphere_cd * end_area);
  }
  return damping;
}

VehicleTrim trim_vehicle(const VehiclesConfig& vehicles, const OceanConfig& ocean,
                         const Vector7d& q) {
  const ArmKinematics kinematics(vehicles.arm);
  const Eigen::Isometry3d X_V_B = to_isometry(vehicles.arm.mount);
  const auto X_B_L = kinematics.link_poses(q);
  const double rho_g = ocean.density_kg_m3 * ocean.gravity_mps2;

  VehicleTrim trim;
  trim.dry_mass_kg = vehicles.mass_kg;  // the hull's centre of mass is V's origin
  Eigen::Vector3d mass_moment = Eigen::Vector3d::Zero();
  double arm_volume_m3 = 0.0;
  Eigen::Vector3d arm_volume_moment = Eigen::Vector3d::Zero();
  for (int i = 0; i < 7; ++i) {
    const BodyGeometry link = arm_link_geometry(vehicles.arm, i);
    const Eigen::Vector3d p_V_C = X_V_B * X_B_L[static_cast<std::size_t>(i)] * link.X_L_C.translation();
    trim.dry_mass_kg += link.mass_kg;
    mass_moment += link.mass_kg * p_V_C;
    arm_volume_m3 += link.volume_m3;
    arm_volume_moment += link.volume_m3 * p_V_C;
  }
  trim.p_V_CG = mass_moment / trim.dry_mass_kg;
  trim.hull_volume_m3 = vehicles.hull.displaced_volume_m3.has_value()
                            ? *vehicles.hull.displaced_volume_m3
                            : (trim.dry_mass_kg * ocean.gravity_mps2 + vehicles.hull.net_buoyancy_n) /
                                      rho_g -
                                  arm_volume_m3;
  if (!(trim.hull_volume_m3 > 0.0)) {
    throw std::invalid_argument(
        "vehicles.hull.net_buoyancy_n (" + std::to_string(vehicles.hull.net_buoyancy_n) +
        " N) leaves the hull no displaced volume: the trimmed vehicle would displace " +
        std::to_string(trim.hull_volume_m3 + arm_volume_m3) + " m³, the arm alone " +
        std::to_string(arm_volume_m3) + " m³");
  }
  trim.volume_m3 = trim.hull_volume_m3 + arm_volume_m3;
  // Combined centre of buoyancy BG above the combined centre of gravity (z_V points down).
  trim.p_V_CB = trim.p_V_CG - vehicles.hull.cb_above_cg_m * Eigen::Vector3d::UnitZ();
  trim.p_V_CB_hull = (trim.volume_m3 * trim.p_V_CB - arm_volume_moment) / trim.hull_volume_m3;
  return trim;
}

}  // namespace shoal::physics
