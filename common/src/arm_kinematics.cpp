#include "shoal/common/arm_kinematics.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace shoal {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

void require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("ArmKinematics: " + what);
}

}  // namespace

JacobianPseudoInverse pseudo_inverse(const Matrix67d& J, double damping_threshold) {
  // J = U Σ Vᵀ with the full 7×7 V: its seventh column spans the kernel a 6×7 J always has.
  const Eigen::JacobiSVD<Matrix67d> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector6d& sigma = svd.singularValues();  // descending
  const Matrix7d& V = svd.matrixV();
  const double eps2 = damping_threshold * damping_threshold;
  const double zero = 1e-12 * std::max(sigma[0], 1.0);

  JacobianPseudoInverse result;
  result.min_singular_value = sigma[5];
  Vector6d gain = Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    if (sigma[i] <= zero) continue;  // a true singular direction: no inverse, in N below
    // 1/σ while σ >= ε; σ/ε² below it, which falls continuously from 1/ε to 0 at σ = 0
    // (singular-value-wise damping: the well-conditioned directions stay exact).
    gain[i] = sigma[i] / std::max(sigma[i] * sigma[i], eps2);
    result.damped = result.damped || sigma[i] * sigma[i] < eps2;
    result.N.noalias() -= V.col(i) * V.col(i).transpose();
  }
  result.damped = result.damped || sigma[5] <= zero;
  result.J_pinv.noalias() = V.leftCols<6>() * gain.asDiagonal() * svd.matrixU().transpose();
  return result;
}

ArmKinematics::ArmKinematics(const ArmConfig& arm)
    : ArmKinematics(arm.dh, arm.joint_lower_deg * kDegToRad, arm.joint_upper_deg * kDegToRad,
                    arm.max_joint_speed_dps * kDegToRad) {}

ArmKinematics::ArmKinematics(const std::vector<DhRow>& dh, const Vector7d& joint_lower_rad,
                             const Vector7d& joint_upper_rad, double max_joint_speed_radps)
    : lower_(joint_lower_rad), upper_(joint_upper_rad), max_speed_(max_joint_speed_radps) {
  require(dh.size() == kJoints, "the DH table has " + std::to_string(dh.size()) +
                                    " rows, Table 2's arm needs 7");
  for (int i = 0; i < kJoints; ++i) {
    require(std::isfinite(lower_[i]) && std::isfinite(upper_[i]) && lower_[i] < upper_[i],
            "joint " + std::to_string(i + 1) + " has an empty range");
    const DhRow& row = dh[static_cast<std::size_t>(i)];
    const double alpha = row.alpha_deg * kDegToRad;
    rows_[static_cast<std::size_t>(i)] = {row.theta_offset_deg * kDegToRad, row.d_m, row.a_m,
                                          std::cos(alpha), std::sin(alpha)};
  }
  require(std::isfinite(max_speed_) && max_speed_ > 0.0,
          "the joint speed limit must be positive");
}

Eigen::Isometry3d ArmKinematics::link_transform(int index, double q_i) const {
  // Table 2, standard DH: Rz(θ)·Tz(d)·Tx(a)·Rx(α) =
  //   [cθ  −sθ·cα   sθ·sα   a·cθ]
  //   [sθ   cθ·cα  −cθ·sα   a·sθ]
  //   [0    sα      cα      d   ]
  const Row& row = rows_[static_cast<std::size_t>(index)];
  const double theta = q_i + row.theta_offset;
  const double ct = std::cos(theta);
  const double st = std::sin(theta);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() << ct, -st * row.cos_alpha, st * row.sin_alpha,  //
      st, ct * row.cos_alpha, -ct * row.sin_alpha,            //
      0.0, row.sin_alpha, row.cos_alpha;
  X.translation() << row.a * ct, row.a * st, row.d;
  return X;
}

std::array<Eigen::Isometry3d, ArmKinematics::kJoints> ArmKinematics::link_poses(
    const Vector7d& q) const {
  std::array<Eigen::Isometry3d, kJoints> X_B_L;
  Eigen::Isometry3d X_B_Lprev = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kJoints; ++i) {
    X_B_Lprev = X_B_Lprev * link_transform(i, q[i]);
    X_B_L[static_cast<std::size_t>(i)] = X_B_Lprev;
  }
  return X_B_L;
}

Eigen::Isometry3d ArmKinematics::end_effector(const Vector7d& q) const {
  return link_poses(q).back();
}

Matrix67d ArmKinematics::jacobian(const Vector7d& q) const { return jacobian(link_poses(q)); }

Matrix67d ArmKinematics::jacobian(const std::array<Eigen::Isometry3d, kJoints>& X_B_L) {
  Matrix67d J_B_EE;
  J_B_EE.topRows<3>() = point_jacobian(X_B_L, kJoints, X_B_L.back().translation());
  J_B_EE.bottomRows<3>().col(0) = Eigen::Vector3d::UnitZ();
  for (int i = 1; i < kJoints; ++i) {
    J_B_EE.bottomRows<3>().col(i) = X_B_L[static_cast<std::size_t>(i - 1)].linear().col(2);
  }
  return J_B_EE;
}

Matrix37d ArmKinematics::point_jacobian(const std::array<Eigen::Isometry3d, kJoints>& X_B_L,
                                        int link, const Eigen::Vector3d& p_B_P) {
  if (link < 1 || link > kJoints) {
    throw std::invalid_argument("ArmKinematics: point_jacobian of link " + std::to_string(link) + ", not in 1..7");
  }
  Matrix37d J = Matrix37d::Zero();
  // Joint i turns link i about z of frame L(i−1) through that frame's origin (L0 = B).
  Eigen::Vector3d z_B = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d p_B_joint = Eigen::Vector3d::Zero();
  for (int i = 0; i < link; ++i) {
    J.col(i) = z_B.cross(p_B_P - p_B_joint);
    z_B = X_B_L[static_cast<std::size_t>(i)].linear().col(2);
    p_B_joint = X_B_L[static_cast<std::size_t>(i)].translation();
  }
  return J;
}

double ArmKinematics::joint_limit_cost(const Vector7d& q) const {
  const Vector7d middle = 0.5 * (lower_ + upper_);
  return 0.5 * ((q - middle).array() / (upper_ - lower_).array()).square().sum();
}

Vector7d ArmKinematics::joint_limit_cost_gradient(const Vector7d& q) const {
  const Vector7d middle = 0.5 * (lower_ + upper_);
  return ((q - middle).array() / (upper_ - lower_).array().square()).matrix();
}

Vector7d ArmKinematics::null_space_velocity(const Vector7d& q, const JointVelocityOptions& options,
                                            const std::optional<PostureTask>& posture) const {
  require(std::isfinite(options.null_space_gain) && options.null_space_gain >= 0.0,
          "null_space_gain must be >= 0");
  require(!posture || (posture->q_ref_rad.allFinite() && std::isfinite(posture->gain_per_s) &&
                       posture->gain_per_s >= 0.0),
          "the posture task must be finite and its gain >= 0");
  return posture ? Vector7d(posture->gain_per_s * (posture->q_ref_rad - q))
                 : Vector7d(-options.null_space_gain * joint_limit_cost_gradient(q));
}

JointVelocityCommand ArmKinematics::joint_velocities(const Vector7d& q, const Vector6d& V_B_EE,
                                                     const JointVelocityOptions& options,
                                                     const std::optional<PostureTask>& posture) const {
  require(q.allFinite(), "joint angles are not finite");
  require(V_B_EE.allFinite(), "the end-effector twist is not finite");
  require(std::isfinite(options.damping_threshold) && options.damping_threshold >= 0.0,
          "damping_threshold must be >= 0");
  // Minimum-norm solution of J q̇ = v_e (the paper's quadratic cost on q̇, after eq. 18) plus the
  // joint-limit task (or the posture task) in the null space.
  const JacobianPseudoInverse inverse = pseudo_inverse(jacobian(q), options.damping_threshold);
  const Vector7d qdot_0 = null_space_velocity(q, options, posture);
  JointVelocityCommand command = limit_rates(q, inverse.J_pinv * V_B_EE + inverse.N * qdot_0, options.dt_s);
  command.damped = inverse.damped;
  command.min_singular_value = inverse.min_singular_value;
  return command;
}

JointVelocityCommand ArmKinematics::limit_rates(const Vector7d& q, const Vector7d& qdot, double dt_s) const {
  require(q.allFinite(), "joint angles are not finite");
  require(qdot.allFinite(), "the joint velocities are not finite");
  require(std::isfinite(dt_s) && dt_s > 0.0, "dt_s must be positive");
  // One factor for the whole vector (see the header): the largest s with every s·q̇_i inside
  // [lo_i, hi_i]. Both bounds include 0, so s = 0 is always admissible.
  JointVelocityCommand command;
  Vector7d lo;
  Vector7d hi;
  for (int i = 0; i < kJoints; ++i) {
    hi[i] = std::min(max_speed_, std::max(0.0, (upper_[i] - q[i]) / dt_s));
    lo[i] = std::max(-max_speed_, std::min(0.0, (lower_[i] - q[i]) / dt_s));
    if (qdot[i] > hi[i]) command.scale = std::min(command.scale, hi[i] / qdot[i]);
    if (qdot[i] < lo[i]) command.scale = std::min(command.scale, lo[i] / qdot[i]);
  }
  command.limited = command.scale < 1.0;
  // The clip only removes the last rounding of s·q̇_i at a bound.
  command.qdot = (command.scale * qdot).cwiseMax(lo).cwiseMin(hi);
  return command;
}

}  // namespace shoal
