#pragma once
// Kinematics of the I-AUV's 7-DOF arm (the paper's Table 2 and Figure 4): direct kinematics by
// standard (distal) Denavit-Hartenberg, the geometric Jacobian, and the minimum-norm joint
// velocities that realise an end-effector twist with a joint-limit task in the null space
// (the paper's "constrained optimization approach", after eq. 18).
//
// Frames (DESIGN.md, "Frames and names"): B is the arm base (X_V_B is the scenario's
// vehicles.arm.mount), L_i the DH frame of link i (i = 1..7, L_0 = B) and EE the end-effector,
// which is L_7 (Table 2 has no tool offset; the grasp X_CP_EE is the object's business).
// A twist V_B_EE = [v; ω] is the linear velocity of EE's origin and EE's angular velocity,
// both relative to and expressed in B; J_B_EE maps q̇ to it.
//
// Pure Eigen + std; every function is const and allocation-free, so one ArmKinematics may be
// shared between threads.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <vector>

#include "shoal/common/scenario.hpp"

namespace shoal {

using Matrix37d = Eigen::Matrix<double, 3, 7>;
using Matrix67d = Eigen::Matrix<double, 6, 7>;
using Matrix76d = Eigen::Matrix<double, 7, 6>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;

// J⁺ and the null-space projector of a 6×7 Jacobian, from one SVD J = U Σ Vᵀ.
struct JacobianPseudoInverse {
  // [rad/m | 1] J⁺ = V Σ⁺ Uᵀ with each 1/σ_i replaced by σ_i / max(σ_i², ε²): the exact
  // Moore-Penrose inverse while every σ_i >= ε, bounded by 1/ε below it
  Matrix76d J_pinv = Matrix76d::Zero();
  // [1] N = I − V_r V_rᵀ over the numerically non-zero singular directions: J·N = 0 to
  // rounding whatever the damping (so null-space motion never moves the end-effector)
  Matrix7d N = Matrix7d::Identity();
  // [m/rad, mixed] the smallest of J's six singular values
  double min_singular_value = 0.0;
  // some σ_i < ε: J·J⁺ ≠ I, a commanded twist is then followed only approximately
  bool damped = false;
};

// J⁺ and N of `J` (see JacobianPseudoInverse). `damping_threshold` is ε [mixed units, as J];
// >= 0 (0 = undamped Moore-Penrose; singular values below 1e-12·max(σ_max, 1) count as zero).
JacobianPseudoInverse pseudo_inverse(const Matrix67d& J, double damping_threshold);

// How joint_velocities() resolves a twist.
struct JointVelocityOptions {
  // [s] time the command holds (the control period); > 0; the clamp keeps q + q̇·dt_s inside
  // the joint limits
  double dt_s = 0.02;
  // [rad²/s] k_0 of the null-space task q̇_0 = −k_0·∇H(q) (see joint_limit_cost); >= 0
  // (0 = no null-space motion); a placeholder the vehicle agent tunes
  double null_space_gain = 1.0;
  // [mixed units, as J] ε of pseudo_inverse(); >= 0. Over uniformly random postures of Table 2's
  // arm σ_min has a median of about 0.065 and falls below 0.01 for about 9 % of them; below ε
  // the inverse is damped rather than exact (and |q̇| <= |v_e|/ε)
  double damping_threshold = 0.01;
};

// A null-space task that holds a posture instead of the joint-limit task: q̇_0 = k_p·(q_ref − q)
// (control.transport: the start posture, clear of the carried object; the joint range's middle
// draws a welded arm's elbow into it).
struct PostureTask {
  Vector7d q_ref_rad = Vector7d::Zero();  // [rad] finite
  double gain_per_s = 0.0;                // [1/s] k_p; >= 0
};

// The joint velocity command and how it came about.
struct JointVelocityCommand {
  // [rad/s] q̇ = s·(J⁺ v_e + N q̇_0), every joint within its speed and position limits
  Vector7d qdot = Vector7d::Zero();
  // [1] s in [0, 1]: the one factor the whole unclamped q̇ was scaled by (1 = none)
  double scale = 1.0;
  // s < 1: a joint speed or position limit cut the command down
  bool limited = false;
  // the Jacobian was damped (near a singularity): J·q̇ = s·v_e only approximately
  bool damped = false;
  // [mixed units] σ_min of J at q
  double min_singular_value = 0.0;
};

// Direct kinematics, Jacobian and resolved-rate control of one arm.
class ArmKinematics {
 public:
  static constexpr int kJoints = 7;

  // From the scenario's arm: its DH rows (Table 2, exactly 7), joint limits and joint speed
  // limit. Throws std::invalid_argument on a table without 7 rows, an empty joint range or a
  // non-positive speed limit (a loaded scenario has been validated against all three).
  explicit ArmKinematics(const ArmConfig& arm);
  // The same from parts: limits in [rad] with lower < upper, max_joint_speed [rad/s] > 0.
  ArmKinematics(const std::vector<DhRow>& dh, const Vector7d& joint_lower_rad,
                const Vector7d& joint_upper_rad, double max_joint_speed_radps);

  // X_L(i−1)_Li = Rz(q_i + θ_offset_i)·Tz(d_i)·Tx(a_i)·Rx(α_i), i = 1..7 (Table 2, standard DH);
  // `index` is i − 1 in [0, 7).
  Eigen::Isometry3d link_transform(int index, double q_i) const;
  // X_B_Li for i = 1..7 (element i − 1): X_B_Li = X_B_L(i−1)·X_L(i−1)_Li.
  std::array<Eigen::Isometry3d, kJoints> link_poses(const Vector7d& q) const;
  // X_B_EE = X_B_L7.
  Eigen::Isometry3d end_effector(const Vector7d& q) const;
  // J_B_EE (6×7, rows [v; ω] of EE in B): column i is [z_{i−1} × (p_B_EE − p_B_L(i−1)); z_{i−1}],
  // every joint revolute about z of the previous DH frame.
  Matrix67d jacobian(const Vector7d& q) const;
  // The same from the link poses X_B_L of link_poses(q) (one direct kinematics serves both).
  static Matrix67d jacobian(const std::array<Eigen::Isometry3d, kJoints>& X_B_L);
  // The position Jacobian of a point P carried by link `link` (1..7), at p_B_P [m] in B:
  // column i <= link is z_{i−1} × (p_B_P − p_B_L(i−1)), the columns of the joints beyond it are 0
  // (ṗ_B_P = J·q̇). `X_B_L` from link_poses(q).
  static Matrix37d point_jacobian(const std::array<Eigen::Isometry3d, kJoints>& X_B_L, int link,
                                  const Eigen::Vector3d& p_B_P);

  // Joint-limit cost (Liégeois): H(q) = ½ Σ ((q_i − q̄_i)/(q_max,i − q_min,i))², q̄ the middle of
  // each range; 0 at mid-range. Its gradient ∂H/∂q_i = (q_i − q̄_i)/(q_max,i − q_min,i)² [1/rad].
  double joint_limit_cost(const Vector7d& q) const;
  Vector7d joint_limit_cost_gradient(const Vector7d& q) const;

  // The null-space task's q̇_0 [rad/s]: k_p·(q_ref − q) with a posture, else −k_0·∇H(q). Throws
  // std::invalid_argument on a non-finite posture or a negative gain.
  Vector7d null_space_velocity(const Vector7d& q, const JointVelocityOptions& options,
                               const std::optional<PostureTask>& posture = std::nullopt) const;

  // Resolved-rate control: q̇ = s·(J⁺ v_e + (I − J⁺J) q̇_0) with q̇_0 = −k_0·∇H(q), the
  // minimum-norm solution of J q̇ = v_e plus joint-limit avoidance in the null space.
  // (I − J⁺J) is JacobianPseudoInverse::N, exact also where J⁺ is damped.
  // Clamp: the WHOLE vector is scaled by the one largest s in [0, 1] for which every joint keeps
  // |q̇_i| <= max speed and q_i + q̇_i·dt inside [lower_i, upper_i] (a joint already outside its
  // range may only move back). Scaling keeps the direction: J q̇ = s·v_e, so the end-effector
  // slows down along the commanded twist instead of drifting off it, as zeroing single joints
  // would make it. The price: a joint at its limit whose task velocity points outwards stops
  // the arm (s = 0, `limited`) until v_e changes; the null-space term exists to keep joints away
  // from there (or `posture` holds the arm's redundancy at a posture). Throws
  // std::invalid_argument on non-finite q or v_e or bad options.
  JointVelocityCommand joint_velocities(const Vector7d& q, const Vector6d& V_B_EE,
                                        const JointVelocityOptions& options = {},
                                        const std::optional<PostureTask>& posture = std::nullopt) const;
  // The clamp of joint_velocities() alone, for a q̇ [rad/s] the caller resolved itself (e.g. with a
  // task of its own beside J⁺ v_e + N q̇_0): s·q̇ with the one largest s in [0, 1] that keeps every
  // joint within its speed and position limits over `dt_s` [s] > 0. `damped` and
  // `min_singular_value` are left for the caller. Throws std::invalid_argument on non-finite q or
  // q̇ or a bad dt_s.
  JointVelocityCommand limit_rates(const Vector7d& q, const Vector7d& qdot, double dt_s) const;

  const Vector7d& joint_lower_rad() const { return lower_; }
  const Vector7d& joint_upper_rad() const { return upper_; }
  double max_joint_speed_radps() const { return max_speed_; }

 private:
  // One DH row in radians.
  struct Row {
    double theta_offset = 0.0;
    double d = 0.0;
    double a = 0.0;
    double cos_alpha = 1.0;
    double sin_alpha = 0.0;
  };
  std::array<Row, kJoints> rows_{};
  Vector7d lower_;
  Vector7d upper_;
  double max_speed_ = 0.0;
};

}  // namespace shoal
