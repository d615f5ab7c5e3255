#pragma once
// A task beside the arm's end-effector task that keeps every link clear of the object its gripper
// is welded to (issue 28, item 3; control.transport.arm_object_clearance_m; measurements in
// docs/scenario.md, "Arms clear of the object").
//
// The physics. Table 2's arm is shoulder–elbow–wrist: joint 1 turns link 1 about its own axis, so
// the shoulder S (origin of L1 = L2) never moves in B; joints 5–7 turn about axes through the
// wrist W (L5 = L6), which the welded end-effector holds in B. With the grasp held, the elbow E
// (L3 = L4) can only swing round the points 0.3 m from both S and W. The start posture folds the
// elbow completely (q4 = 90°, θ4 = 180°): W sits on S, J loses two ranks (σ5 = σ6 = 0 there) and E
// may swing over a whole sphere about S, one way in J's exact null space and the other along a
// direction of σ ≈ |S − W| (under 0.02 in cruise). The damped J⁺ turns tiny components of v_e
// along that second direction into swings of up to 1.6 rad/s, and that is what lowered the rear
// elbows onto the object (v3 on a current scene, 0–260 s: +0.002 m of elbow height commanded
// through the exact null space, −0.633 m along the near-singular direction; so a null-space term
// alone, joint-limit or posture, cannot hold it). So the task moves the joints in the directions the
// damped inverse leaves free, P = I − J⁺J (= N where every σ >= ε; near the fold it also holds
// the fold's second swing, with weight 1 − σ²/ε²), which move the end-effector by less than ε
// per rad/s of joint speed (they span only directions with σ < ε) and not at all where J is
// well conditioned.
//
// The object is welded to the end-effector, so under such motion it stays put in B: each link's
// clearance gradient g = ∂d/∂q with the box held in B, projected by P, is what this motion can do
// about it. Links 1 and 2 (B to S) are beyond any joint's reach (their g is 0: B and S never
// move in B); the shoulder's place over the object is the vehicle's place relative to it.
//
// The task. Every link i of 1–6 (link 7 is the welded gripper) whose clearance d_i is, or at the
// speed the other tasks drive it will be one drive lag τ from now, below the activation distance
// d_a asks, with a_i = P g_i and v_i = max(0, −g_iᵀ q̇_p) what the other tasks' q̇_p = J⁺v_e + N q̇_0
// would take from d_i per second (what they add is left to them),
//   a_iᵀ q̇_c = k·max(0, d_a − d_i) + v_i
// the feedback closing its deficit at the rate k plus that loss fed forward. The rows are solved
// together by damped least squares, each weighted by its depth into the zone,
// w_i = min(1, (d_a − d_i + τ·v_i)/d_a), so a link enters softly (q̇_c is continuous) and rows of
// one point (the elbow ends links 3 and 5 and centres housing 4) count once:
//   q̇_c = (Σ w_i² a_i a_iᵀ + λ² I)⁻¹ Σ w_i² a_i·target_i.
// Gains, by rule from the scenario:
//   τ = D/K, the lag of the joint drives (the task's stiffness K and damping D; 20/40 = 0.5 s for
//     the compliant arm), at least one control tick: a command shows in the encoders that late;
//   k = 1/(4τ) (0.5 /s): an integrator in series with a lag τ is critically damped at that gain;
//   λ = k·d_a/ω_max, ω_max the joint speed limit: the feedback step of one row, at most
//     k(d_a − d)/(2λ), stays within half the speed limit, the other half left to the rest.
//
// The geometry is the physics' (physics_server arm_link_geometry): a link with a DH offset is a
// cylinder of radius r = link_diameter_m/2 between consecutive DH origins, taken as its capsule;
// the others are housings, spheres of radius r on their DH origin; the object is its box
// object.size_m centred on the object frame's origin, with sharp edges (Bullet rounds them, so
// the model errs on the safe side). The clearance is signed (negative once a link's surface is
// inside), so a link in contact is pushed out the same way.
//
// Pure Eigen + std, allocation-free per call: it runs every tick in every agent.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

#include "shoal/common/arm_kinematics.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal::vehicle {

// The signed distance from a point to a box, and its gradient.
struct BoxDistance {
  // [m] to the box's surface; negative inside (minus the depth below the nearest face)
  double distance_m = 0.0;
  // [1] unit gradient of distance_m: away from the nearest box point outside, the nearest
  // face's outward normal inside
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};
// p [m] in the box's frame (box centred on its origin), half extents h [m] > 0.
BoxDistance box_signed_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& half_extents_m);

// One link's clearance from the box and how it changes with the joints.
struct LinkClearance {
  // [m] signed distance from the link's surface (capsule or sphere) to the box
  double distance_m = 0.0;
  // 1..6
  int link = 0;
  // [m] the point of the link's axis nearest the box, in B
  Eigen::Vector3d p_B_point = Eigen::Vector3d::Zero();
  // [1] the box distance's unit gradient at that point, in B
  Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
  // [m/rad] ∂distance_m/∂q with the box held where it is in B
  Vector7d gradient = Vector7d::Zero();
};

class ArmClearance {
 public:
  static constexpr int kLinks = ArmKinematics::kJoints - 1;  // link 7 is welded to the object
  using Links = std::array<LinkClearance, kLinks>;

  // From the scenario's arm (DH rows, link diameter, the task's drive gains, joint speed limit),
  // the object's box [m], d_a = `activation_m` [m] > 0 and the control tick [s] > 0. Throws
  // std::invalid_argument otherwise. @pre arm validated (7 DH rows, positive stiffness).
  ArmClearance(const ArmConfig& arm, const Eigen::Vector3d& object_size_m, double activation_m, double tick_s);

  // Links 1..6 (element i − 1) against the box at X_B_obj (the object frame in B; the agent's is
  // (X_obj_V·X_V_B)⁻¹ from eq. 10), the links at X_B_L = link_poses(q).
  Links links(const std::array<Eigen::Isometry3d, ArmKinematics::kJoints>& X_B_L,
              const Eigen::Isometry3d& X_B_obj) const;

  // q̇_c [rad/s] (see the file comment) for `links`, J at the same q and its `inverse` (from
  // pseudo_inverse(J, ε)), and the other tasks' q̇_p [rad/s]. Exactly 0 while no link is within
  // d_a, nor will be one drive lag from now at the rate q̇_p drives it.
  Vector7d velocity(const Links& links, const Matrix67d& J, const JacobianPseudoInverse& inverse,
                    const Vector7d& qdot_p) const;

  double activation_m() const { return activation_m_; }
  double lag_s() const { return lag_s_; }                         // τ
  double rate_per_s() const { return rate_per_s_; }               // k
  double damping_m_per_rad() const { return damping_m_per_rad_; }  // λ

 private:
  Eigen::Vector3d half_extents_m_;
  double radius_m_;
  // per link 1..7: a cylinder between the origins of L(i−1) and L_i (true) or a housing on L_i's
  std::array<bool, ArmKinematics::kJoints> cylinder_{};
  double activation_m_;
  double lag_s_;
  double rate_per_s_;
  double damping_m_per_rad_;
};

}  // namespace shoal::vehicle
