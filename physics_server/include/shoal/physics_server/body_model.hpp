#pragma once
// Mass, shape, volume and drag of the I-AUV's rigid bodies (DESIGN.md, "Geometry and vehicle
// defaults"; the paper's Figure 3 and eq. 18), and the trim of a vehicle with its arm. Pure
// Eigen + std: the World turns these into Bullet bodies, the tests into predictions.
//
// Frames: L is a body's reference frame (V for the hull, the DH frame L_i for arm link i), C its
// principal frame (origin at the centre of mass, which is also the centroid: bodies are uniform;
// a cylinder's axis is z_C). Bullet's link frames are the C frames.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "shoal/common/scenario.hpp"

namespace shoal::physics {

enum class BodyShape { kBox, kCylinder, kSphere };

// One uniform rigid body.
struct BodyGeometry {
  BodyShape shape = BodyShape::kBox;
  // [m] box: extents along x_C, y_C, z_C; cylinder: (diameter, diameter, length); sphere: (d, d, d)
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  // [kg] dry mass; > 0
  double mass_kg = 0.0;
  // X_L_C: principal frame in the body's reference frame
  Eigen::Isometry3d X_L_C = Eigen::Isometry3d::Identity();
  // [kg·m²] dry principal moments about C
  Eigen::Vector3d inertia_C = Eigen::Vector3d::Zero();
  // [m³] solid volume (a link displaces its whole volume)
  double volume_m3 = 0.0;
};

// Drag coefficients of the arm links, which the scenario does not carry (yet): quadratic drag
// ½·ρ·C_d·A on the velocity relative to the current, per axis of C; no linear or rotational
// damping on links.
struct LinkDragConfig {
  // [1] cylinder in cross flow (A = diameter × length); >= 0
  double cylinder_cross_cd = 1.0;
  // [1] cylinder end-on (A = π·r²); >= 0
  double cylinder_axial_cd = 0.8;
  // [1] sphere (A = π·r²); >= 0
  double sphere_cd = 0.5;
};

// The hull: a box of hull.size_m centred on V's origin, axes along V.
BodyGeometry hull_geometry(const VehiclesConfig& vehicles);
// Arm link i (index = i − 1 in [0, 7)): links with a DH offset (a, d) ≠ 0 are cylinders of
// arm.link_diameter_m from the origin of L_(i−1) to the origin of L_i; the others (joint
// housings) are spheres of that diameter centred on L_i's origin. Throws std::invalid_argument
// on a bad index.
BodyGeometry arm_link_geometry(const ArmConfig& arm, int index);
// The object: a box of object.size_m centred on the object frame.
BodyGeometry object_geometry(const ObjectConfig& object);

// Hydrodynamic coefficients of one body in its frame C, DOF order surge..yaw (eq. 17).
struct BodyDamping {
  // [N·s/m | N·m·s/rad]
  Vector6d linear = Vector6d::Zero();
  // [N·s²/m² | N·m·s²/rad²]
  Vector6d quadratic = Vector6d::Zero();
};
// ½·ρ·C_d·A per translational axis of C for an arm link, from its shape.
BodyDamping link_damping(const BodyGeometry& link, const LinkDragConfig& drag,
                         double density_kg_m3);

// The trim of one vehicle with its arm at posture q (DESIGN.md): the hull displaces what makes
// buoyancy − weight of hull + arm equal hull.net_buoyancy_n (unless hull.displaced_volume_m3 is
// given), and its centre of buoyancy is placed so that the combined centre of buoyancy lies
// hull.cb_above_cg_m straight above (−z_V) the combined centre of gravity.
struct VehicleTrim {
  // [m³] hull displacement
  double hull_volume_m3 = 0.0;
  // [m] the hull's centre of buoyancy in V
  Eigen::Vector3d p_V_CB_hull = Eigen::Vector3d::Zero();
  // [m] combined centre of gravity (dry masses) of hull + arm in V
  Eigen::Vector3d p_V_CG = Eigen::Vector3d::Zero();
  // [m] combined centre of buoyancy of hull + arm in V
  Eigen::Vector3d p_V_CB = Eigen::Vector3d::Zero();
  // [kg] dry mass of hull + arm
  double dry_mass_kg = 0.0;
  // [m³] displacement of hull + arm
  double volume_m3 = 0.0;
};
// Throws std::invalid_argument, naming vehicles.hull.net_buoyancy_n, when the arm alone displaces
// so much that the hull would need a non-positive volume (only with an `auto` volume).
VehicleTrim trim_vehicle(const VehiclesConfig& vehicles, const OceanConfig& ocean,
                         const Vector7d& q);

}  // namespace shoal::physics
