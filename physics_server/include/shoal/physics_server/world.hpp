#pragma once
// The simulated world (DESIGN.md, "Processes"; issue 3): a Bullet btMultiBodyDynamicsWorld with
// the multibody constraint solver, n I-AUVs (each a floating-base btMultiBody — the hull —
// carrying the 7-DOF arm of Table 2 on its mount X_V_B, standard DH, revolute joints), the
// object as a floating btMultiBody welded to every gripper by a btMultiBodyFixedConstraint (n
// closed loops), hydrodynamics on every body, thrusters and joint drives. No DDS: the
// physics process and the in-process engine drive it through set_*() and step().
//
// Bullet's world frame is W (NED), so gravity points along +z; Bullet's own gravity is off and
// every weight is applied explicitly with the dry mass, the Bullet masses carrying the
// translational added mass (DESIGN.md). Every base and link has a collider (without one a
// btMultiBodyFixedConstraint is silently ignored); pairs within one vehicle and a gripper with
// the object it holds never collide. Contacts are resolved and listed by contacts(), not yet
// written to contacts.csv. Arm joint limits are enforced on the drives' references only.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/physics_server/body_model.hpp"

namespace shoal::physics {

// How a World is built beyond the scenario.
struct WorldOptions {
  // [rad] initial joint angles per vehicle; empty = default_posture() for every vehicle; else
  // one per vehicle. Each vehicle is trimmed at its initial posture.
  std::vector<Vector7d> q0;
  // Build the object and weld it to the grippers. Then each vehicle's initial pose follows from
  // the object's (object.initial_position_m, heading of the track's first leg), its connection
  // point, the grasp and the arm's direct kinematics at q0 (eq. 10 read forwards).
  bool with_object = true;
  // X_W_V at t = 0 per vehicle, used only without the object; empty = vehicle i at
  // initial_G_d + (0, 3·i, 0), level, heading along the track.
  std::vector<Eigen::Isometry3d> X_W_V0;
  // Drag of the arm links (not in the scenario yet).
  LinkDragConfig link_drag;
};

// An arm posture with the end-effector below the mount, |p_B − p_EE| ≈ 0.6 m (in the default
// WS range [0.3, 0.8] m), away from the joint limits.
Vector7d default_posture();

// A touching pair of bodies after a step: names "v<i>.hull", "v<i>.link<j>" (j = 1..7),
// "object"; depth > 0 is penetration.
struct Contact {
  std::string body_a;
  std::string body_b;
  // [m] the deepest point of the pair
  double depth_m = 0.0;
};

class World {
 public:
  static constexpr int kArmJoints = 7;

  // Builds the world from a validated scenario. Throws std::invalid_argument on options that do
  // not match the scenario (wrong counts) or a vehicle that cannot be trimmed.
  World(const Scenario& scenario, const WorldOptions& options = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  int vehicle_count() const;
  bool has_object() const;

  // [N] thrust commands of vehicle i (one per thruster of the layout), saturated and lagged.
  void set_thrust_commands(int vehicle, const Eigen::VectorXd& thrusts_n);
  // [rad/s] commanded joint velocities of vehicle i, integrated to the joints' reference.
  void set_joint_velocity_commands(int vehicle, const Vector7d& qdot_radps);

  // Advances by one physics substep h = scenario.run.substep_s.
  void step();
  // Advances by `steps` substeps.
  void step(int steps);
  // [s] simulated time.
  double time_s() const;
  double substep_s() const;

  // X_W_V of vehicle i's hull (V at the hull's centre).
  Eigen::Isometry3d X_W_V(int vehicle) const;
  // [m/s] velocity of V's origin and [rad/s] the hull's angular velocity, both in W.
  Eigen::Vector3d v_W_V(int vehicle) const;
  Eigen::Vector3d w_W_V(int vehicle) const;
  // [rad], [rad/s] joint angles and rates.
  Vector7d q(int vehicle) const;
  Vector7d qdot(int vehicle) const;
  // X_W_Li for i = 1..7 (element i − 1): the DH frames as Bullet has them.
  std::array<Eigen::Isometry3d, kArmJoints> link_poses(int vehicle) const;
  // X_W_obj; throws std::logic_error without the object.
  Eigen::Isometry3d X_W_obj() const;
  // [N] the thrusts vehicle i produces now.
  Eigen::VectorXd thrusts_n(int vehicle) const;
  // The trim vehicle i got at load.
  const VehicleTrim& trim(int vehicle) const;

  // Sets vehicle i's joint angles (and the drives' references) directly, joint rates to zero;
  // for kinematic checks and set-ups. Only without the object (the welds would break).
  void set_joint_positions(int vehicle, const Vector7d& q);
  // Sets vehicle i's hull pose and twist (v_W of V's origin, ω_W); only without the object.
  void set_vehicle_state(int vehicle, const Eigen::Isometry3d& X_W_V, const Eigen::Vector3d& v_W,
                         const Eigen::Vector3d& w_W);
  // The largest weld error over the grippers: position [m] and angle [rad] between the gripper
  // frame and its connection point's grasp frame; zeros without the object.
  std::pair<double, double> max_weld_error() const;
  // [J] mechanical energy: kinetic (Bullet masses, so the added mass's fluid energy counts),
  // hydrostatic potential (weight − buoyancy, z_W down) and the joint drives' springs
  // ½·K·(q_ref − q)², summed over every body.
  double mechanical_energy();
  // The pairs in contact (Bullet's manifolds with points at or below zero distance).
  std::vector<Contact> contacts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal::physics
