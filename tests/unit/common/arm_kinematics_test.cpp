// The arm's kinematics (Table 2, standard DH): direct kinematics against a hand-worked posture
// and an independently written transform chain, the Jacobian against finite differences of
// the direct kinematics, the position Jacobian of a point on a link likewise, and the
// resolved-rate command q̇ = J⁺v_e + (I − J⁺J)q̇_0: exact where feasible, null-space motion
// invisible at the end-effector, joints never past their limits, and its parts (J from link poses,
// null_space_velocity, limit_rates) giving the same command bit for bit.
#include "shoal/common/arm_kinematics.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr int kSamples = 1000;

// Standard DH written out independently of the library: each factor of
// Rz(θ + offset)·Tz(d)·Tx(a)·Rx(α) as its own Eigen object, composed in that order.
Eigen::Isometry3d reference_link_transform(const DhRow& row, double q_i) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X = X * Eigen::AngleAxisd(q_i + row.theta_offset_deg * kDeg, Eigen::Vector3d::UnitZ());
  X = X * Eigen::Translation3d(0.0, 0.0, row.d_m);
  X = X * Eigen::Translation3d(row.a_m, 0.0, 0.0);
  X = X * Eigen::AngleAxisd(row.alpha_deg * kDeg, Eigen::Vector3d::UnitX());
  return X;
}

std::vector<Eigen::Isometry3d> reference_link_poses(const std::vector<DhRow>& dh,
                                                    const Vector7d& q) {
  std::vector<Eigen::Isometry3d> X_B_L;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    X = X * reference_link_transform(dh[static_cast<std::size_t>(i)], q[i]);
    X_B_L.push_back(X);
  }
  return X_B_L;
}

// The rotation vector (axis·angle) of R.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

class ArmKinematicsTest : public test::ShoalTest {
 protected:
  ArmConfig arm_;  // the scenario defaults: Table 2, d1 = d3 = d5 = d7 = 0.3 m, ±160°, 60°/s
  ArmKinematics kinematics_{arm_};
  std::mt19937_64 rng_{20160217};

  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }
  // q uniformly inside the joint limits shrunk by `margin_rad` on each side.
  Vector7d random_q(double margin_rad = 0.0) {
    Vector7d q;
    for (int i = 0; i < 7; ++i) {
      q[i] = uniform(kinematics_.joint_lower_rad()[i] + margin_rad,
                     kinematics_.joint_upper_rad()[i] - margin_rad);
    }
    return q;
  }
  Vector6d random_twist(double max_linear_mps, double max_angular_radps) {
    Vector6d v;
    for (int i = 0; i < 3; ++i) v[i] = uniform(-max_linear_mps, max_linear_mps);
    for (int i = 3; i < 6; ++i) v[i] = uniform(-max_angular_radps, max_angular_radps);
    return v;
  }
  double sigma_min(const Vector7d& q) const {
    return pseudo_inverse(kinematics_.jacobian(q), 0.0).min_singular_value;
  }
  // A random q (within `margin_rad` of no limit) whose Jacobian has σ_min >= `at_least`.
  Vector7d random_well_conditioned_q(double at_least, double margin_rad) {
    for (;;) {
      const Vector7d q = random_q(margin_rad);
      if (sigma_min(q) >= at_least) return q;
    }
  }
};

// ---- direct kinematics --------------------------------------------------------------------

// q = 0 by hand. With a = 0 every frame origin moves by d_i along z_{i−1}, so
// p_B_EE = d1·z0 + d3·z2 + d5·z4 + d7·z6. Rotating through Table 2's α and θ offsets at q = 0:
//   z0 = z1·… : z0 = (0,0,1); z1 = Rx(90°)z = (0,−1,0); frame 2 = frame 1·Rz(90°)·Rx(90°) gives
//   x2 = (0,0,1), z2 = (1,0,0); frame 3 = ·Rx(−90°): x3 = (0,0,1), z3 = (0,−1,0); frame 4 =
//   ·Rz(90°)·Rx(90°): x4 = (−1,0,0), z4 = (0,0,1); frame 5 = ·Rx(−90°): z5 = (0,−1,0); frame 6 =
//   ·Rx(90°): x6 = (−1,0,0), y6 = (0,−1,0), z6 = (0,0,1); frame 7 = frame 6 (α7 = 0, θ7 = 0).
// Hence p_B_EE = (d3, 0, d1 + d5 + d7) = (0.3, 0, 0.9) m and R_B_EE = Rz(180°).
TEST_F(ArmKinematicsTest, ZeroPostureMatchesTable2ByHand) {
  const std::array<Eigen::Isometry3d, 7> X_B_L = kinematics_.link_poses(Vector7d::Zero());
  const std::vector<Eigen::Vector3d> p_B_L_expected = {
      {0.0, 0.0, 0.3}, {0.0, 0.0, 0.3}, {0.3, 0.0, 0.3}, {0.3, 0.0, 0.3},
      {0.3, 0.0, 0.6}, {0.3, 0.0, 0.6}, {0.3, 0.0, 0.9}};
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_LT((X_B_L[i].translation() - p_B_L_expected[i]).norm(), 1e-12) << "link " << i + 1;
  }
  EXPECT_LT((X_B_L[1].linear().col(2) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);  // z2
  EXPECT_LT((X_B_L[3].linear().col(2) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);  // z4

  const Eigen::Isometry3d X_B_EE = kinematics_.end_effector(Vector7d::Zero());
  EXPECT_LT((X_B_EE.translation() - Eigen::Vector3d(0.3, 0.0, 0.9)).norm(), 1e-12);
  const Eigen::Matrix3d R_B_EE_expected = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  EXPECT_LT((X_B_EE.linear() - R_B_EE_expected).norm(), 1e-12);
}

// The same posture with four different lengths: (d3, 0, d1 + d5 + d7) tells them apart.
TEST_F(ArmKinematicsTest, ZeroPostureWithDistinctLengthsPlacesEachLength) {
  ArmConfig arm;
  arm.dh = table2_dh(0.31, 0.23, 0.17, 0.11);
  const ArmKinematics kinematics(arm);
  EXPECT_LT((kinematics.end_effector(Vector7d::Zero()).translation() -
             Eigen::Vector3d(0.23, 0.0, 0.31 + 0.17 + 0.11))
                .norm(),
            1e-12);
}

// A single joint turned: q1 = 90° swings the whole arm about z0, so p_B_EE = Rz(90°)·(0.3, 0, 0.9).
TEST_F(ArmKinematicsTest, FirstJointTurnsTheArmAboutTheBaseAxis) {
  Vector7d q = Vector7d::Zero();
  q[0] = kPi / 2.0;
  EXPECT_LT((kinematics_.end_effector(q).translation() - Eigen::Vector3d(0.0, 0.3, 0.9)).norm(),
            1e-12);
}

TEST_F(ArmKinematicsTest, LinkPosesMatchAnIndependentTransformChain) {
  // Table 2 and a table with every parameter non-zero (a, offsets, odd twists), so no term of
  // the closed-form DH matrix goes untested.
  std::vector<DhRow> general;
  for (int i = 0; i < 7; ++i) {
    general.push_back({uniform(-180, 180), uniform(-0.5, 0.5), uniform(-0.5, 0.5),
                       uniform(-180, 180)});
  }
  for (const std::vector<DhRow>& dh : {table2_dh(), general}) {
    ArmConfig arm;
    arm.dh = dh;
    const ArmKinematics kinematics(arm);
    for (int n = 0; n < kSamples; ++n) {
      Vector7d q;
      for (int i = 0; i < 7; ++i) q[i] = uniform(-kPi, kPi);
      const std::array<Eigen::Isometry3d, 7> X_B_L = kinematics.link_poses(q);
      const std::vector<Eigen::Isometry3d> X_B_L_ref = reference_link_poses(dh, q);
      for (std::size_t i = 0; i < 7; ++i) {
        ASSERT_LT((X_B_L[i].matrix() - X_B_L_ref[i].matrix()).cwiseAbs().maxCoeff(), 1e-12)
            << "link " << i + 1 << " at q = " << q.transpose();
      }
      ASSERT_LT((kinematics.end_effector(q).matrix() - X_B_L_ref.back().matrix())
                    .cwiseAbs()
                    .maxCoeff(),
                1e-12);
    }
  }
}

// ---- Jacobian -----------------------------------------------------------------------------

// Column i of J_B_EE against central differences of the direct kinematics: the EE position,
// and the rotation vector of R_B_EE(q + h·e_i)·R_B_EE(q − h·e_i)ᵀ over 2h (ω in B).
TEST_F(ArmKinematicsTest, JacobianMatchesFiniteDifferencesOfDirectKinematics) {
  constexpr double h = 1e-5;
  double worst = 0.0;
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    const Matrix67d J_B_EE = kinematics_.jacobian(q);
    Matrix67d J_fd;
    for (int i = 0; i < 7; ++i) {
      Vector7d q_plus = q;
      Vector7d q_minus = q;
      q_plus[i] += h;
      q_minus[i] -= h;
      const Eigen::Isometry3d X_plus = kinematics_.end_effector(q_plus);
      const Eigen::Isometry3d X_minus = kinematics_.end_effector(q_minus);
      J_fd.col(i) << (X_plus.translation() - X_minus.translation()) / (2.0 * h),
          rotation_vector(X_plus.linear() * X_minus.linear().transpose()) / (2.0 * h);
    }
    const double error = (J_B_EE - J_fd).cwiseAbs().maxCoeff();
    worst = std::max(worst, error);
    ASSERT_LT(error, 1e-6) << "q = " << q.transpose() << "\nJ =\n"
                           << J_B_EE << "\nfinite differences =\n"
                           << J_fd;
  }
  RecordProperty("worst_error", std::to_string(worst));
}

// A point carried by link i (fixed in L_i): its velocity in B is J_P·q̇, against central
// differences of X_B_Li(q)·p_Li. Joints beyond i have zero columns; for the end-effector on link 7
// J_P is J_B_EE's linear rows, and the Jacobian from the link poses is the Jacobian of q.
TEST_F(ArmKinematicsTest, PointJacobianMatchesFiniteDifferencesOfACarriedPoint) {
  constexpr double h = 1e-6;
  double worst = 0.0;
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    const int link = 1 + n % 7;
    const Eigen::Vector3d p_L(uniform(-0.3, 0.3), uniform(-0.3, 0.3), uniform(-0.3, 0.3));
    const auto X_B_L = kinematics_.link_poses(q);
    const Matrix37d J_P =
        ArmKinematics::point_jacobian(X_B_L, link, X_B_L[static_cast<std::size_t>(link - 1)] * p_L);
    const auto p_B = [&](const Vector7d& at) { return kinematics_.link_poses(at)[static_cast<std::size_t>(link - 1)] * p_L; };
    Matrix37d J_fd;
    for (int i = 0; i < 7; ++i) {
      const Vector7d e = h * Vector7d::Unit(i);
      J_fd.col(i) = (p_B(q + e) - p_B(q - e)) / (2.0 * h);
    }
    const double error = (J_P - J_fd).cwiseAbs().maxCoeff();
    worst = std::max(worst, error);
    ASSERT_LT(error, 1e-8) << "link " << link << ", q = " << q.transpose();
    // Joints past the point's link do not move it (an empty block for link 7: Eigen asserts).
    if (link < 7) {
      ASSERT_TRUE(J_P.rightCols(7 - link).isZero(0.0)) << "link " << link;
    }
    const Matrix67d J = kinematics_.jacobian(q);
    ASSERT_EQ(ArmKinematics::jacobian(X_B_L), J);
    ASSERT_EQ(ArmKinematics::point_jacobian(X_B_L, 7, X_B_L.back().translation()), J.topRows<3>());
  }
  RecordProperty("worst_error", std::to_string(worst));
  const auto X_B_L = kinematics_.link_poses(Vector7d::Zero());
  EXPECT_THROW(ArmKinematics::point_jacobian(X_B_L, 0, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(ArmKinematics::point_jacobian(X_B_L, 8, Eigen::Vector3d::Zero()), std::invalid_argument);
}

// ---- pseudo-inverse -----------------------------------------------------------------------

TEST_F(ArmKinematicsTest, PseudoInverseIsExactWhereJacobianHasFullRank) {
  const double eps = JointVelocityOptions{}.damping_threshold;
  for (int n = 0; n < kSamples; ++n) {
    const Matrix67d J = kinematics_.jacobian(random_well_conditioned_q(eps, 0.0));
    const JacobianPseudoInverse inverse = pseudo_inverse(J, eps);
    ASSERT_FALSE(inverse.damped);
    // J⁺ = Jᵀ(J·Jᵀ)⁻¹, written independently.
    const Matrix76d J_pinv_ref = J.transpose() * (J * J.transpose()).inverse();
    ASSERT_LT((inverse.J_pinv - J_pinv_ref).cwiseAbs().maxCoeff(), 1e-9);
    ASSERT_LT((J * inverse.J_pinv - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(),
              1e-9);
    // N = I − J⁺J: a rank-1 projector onto the kernel.
    const Matrix7d N_ref = Matrix7d::Identity() - J_pinv_ref * J;
    ASSERT_LT((inverse.N - N_ref).cwiseAbs().maxCoeff(), 1e-9);
    ASSERT_NEAR(inverse.N.trace(), 1.0, 1e-9);
  }
}

// Joint 4 at q4 = −90° (θ4 = 0) stretches links 3 and 5 into one line: a singular posture. There
// the damped inverse stays bounded by 1/ε and the null space still holds.
TEST_F(ArmKinematicsTest, DampedInverseIsBoundedAtASingularity) {
  Vector7d q = Vector7d::Zero();
  q[3] = -kPi / 2.0;
  const Matrix67d J = kinematics_.jacobian(q);
  ASSERT_LT(sigma_min(q), 1e-9) << "not a singular posture";
  const double eps = 0.01;
  const JacobianPseudoInverse inverse = pseudo_inverse(J, eps);
  EXPECT_TRUE(inverse.damped);
  EXPECT_LE(Eigen::JacobiSVD<Matrix76d>(inverse.J_pinv).singularValues()[0], 1.0 / eps + 1e-9);
  EXPECT_LT((J * inverse.N).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GE(inverse.N.trace(), 2.0 - 1e-9);  // the kernel grew by the lost direction

  // Near (not at) the singularity, damping reports itself and keeps |q̇| <= |v_e|/ε.
  q[3] = -kPi / 2.0 + 1e-3;
  const JointVelocityOptions options{.dt_s = 0.02, .null_space_gain = 0.0,
                                     .damping_threshold = eps};
  const Vector6d v_e = random_twist(0.01, 0.01);
  const JointVelocityCommand command = kinematics_.joint_velocities(q, v_e, options);
  EXPECT_TRUE(command.damped);
  EXPECT_LE(command.qdot.norm(), v_e.norm() / eps + 1e-9);
}

// The physics' start posture (0, −45°, 0, 90°, 0, −45°, 0) folds the elbow completely (θ4 = 180°):
// the wrist centre lies on the shoulder and J loses two ranks, so the arm that carries the object
// starts on a singularity.
TEST_F(ArmKinematicsTest, StartPostureFoldsTheWristOntoTheShoulder) {
  Vector7d q;
  q << 0.0, -45.0 * kDeg, 0.0, 90.0 * kDeg, 0.0, -45.0 * kDeg, 0.0;
  const auto X_B_L = kinematics_.link_poses(q);
  EXPECT_LT((X_B_L[4].translation() - X_B_L[0].translation()).norm(), 1e-12);  // W on S
  const Eigen::JacobiSVD<Matrix67d> svd(kinematics_.jacobian(q));
  EXPECT_GT(svd.singularValues()[3], 0.1);
  EXPECT_LT(svd.singularValues()[4], 1e-12);
  EXPECT_LT(svd.singularValues()[5], 1e-12);
}

// ---- resolved-rate command ----------------------------------------------------------------

// Feasible: J well conditioned, twist small enough that no limit bites. Then J·q̇ = v_e exactly,
// with or without the null-space term.
TEST_F(ArmKinematicsTest, JointVelocitiesRealiseTheTwistWhenFeasible) {
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_well_conditioned_q(0.05, 40.0 * kDeg);
    const Vector6d v_e = random_twist(0.02, 0.02);
    for (const double gain : {0.0, 1.0, 10.0}) {
      const JointVelocityOptions options{.dt_s = 0.02, .null_space_gain = gain};
      const JointVelocityCommand command = kinematics_.joint_velocities(q, v_e, options);
      ASSERT_FALSE(command.limited) << "q = " << q.transpose() << ", gain " << gain;
      ASSERT_FALSE(command.damped);
      ASSERT_EQ(command.scale, 1.0);
      const Matrix67d J = kinematics_.jacobian(q);
      ASSERT_LT((J * command.qdot - v_e).cwiseAbs().maxCoeff(), 1e-9);
      if (gain == 0.0) {
        // Minimum norm: no component along the kernel of J.
        const Eigen::FullPivLU<Matrix67d> lu(J);
        ASSERT_LT(std::abs(lu.kernel().col(0).normalized().dot(command.qdot)), 1e-9);
      }
    }
  }
}

TEST_F(ArmKinematicsTest, NullSpaceMotionNeverMovesTheEndEffector) {
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    const Matrix67d J = kinematics_.jacobian(q);
    // J·(I − J⁺J)·q̇_0 for an arbitrary q̇_0, and for any damping.
    Vector7d qdot_0;
    for (int i = 0; i < 7; ++i) qdot_0[i] = uniform(-1.0, 1.0);
    for (const double eps : {0.0, 0.01, 0.5}) {
      ASSERT_LT((J * pseudo_inverse(J, eps).N * qdot_0).cwiseAbs().maxCoeff(), 1e-9);
    }
    // The command for v_e = 0 is null-space motion alone (clamped or not: s·0 = 0).
    const JointVelocityOptions options{.dt_s = 0.02, .null_space_gain = 20.0};
    const JointVelocityCommand command =
        kinematics_.joint_velocities(q, Vector6d::Zero(), options);
    ASSERT_LT((J * command.qdot).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST_F(ArmKinematicsTest, NullSpaceTermDescendsTheJointLimitCost) {
  constexpr double h = 1e-6;
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    // ∇H against central differences of H.
    const Vector7d gradient = kinematics_.joint_limit_cost_gradient(q);
    for (int i = 0; i < 7; ++i) {
      Vector7d q_plus = q;
      Vector7d q_minus = q;
      q_plus[i] += h;
      q_minus[i] -= h;
      const double fd = (kinematics_.joint_limit_cost(q_plus) -
                         kinematics_.joint_limit_cost(q_minus)) /
                        (2.0 * h);
      ASSERT_NEAR(gradient[i], fd, 1e-8);
    }
    // dH/dt = ∇H·q̇ = −k_0·∇Hᵀ N ∇H <= 0 with v_e = 0.
    const JointVelocityCommand command = kinematics_.joint_velocities(
        q, Vector6d::Zero(), {.dt_s = 0.02, .null_space_gain = 1.0});
    ASSERT_LE(gradient.dot(command.qdot), 1e-15);
  }
  EXPECT_EQ(kinematics_.joint_limit_cost(Vector7d::Zero()), 0.0);
  // At every upper limit each of the seven terms is ½·(½)².
  EXPECT_NEAR(kinematics_.joint_limit_cost(kinematics_.joint_upper_rad()), 7.0 / 8.0, 1e-12);
}

// Random postures, some joints at, near or (measured) beyond their limits, twists far too
// fast: every joint stays within its speed limit and inside its range after one step (or, when
// already outside, does not move further out), and the whole vector is scaled by one factor,
// so J·q̇ = s·v_e.
TEST_F(ArmKinematicsTest, JointsAreNeverCommandedPastTheirLimits) {
  const Vector7d& lower = kinematics_.joint_lower_rad();
  const Vector7d& upper = kinematics_.joint_upper_rad();
  const double max_speed = kinematics_.max_joint_speed_radps();
  constexpr double kRounding = 1e-12;
  int limited = 0;
  for (int n = 0; n < kSamples; ++n) {
    Vector7d q = random_well_conditioned_q(0.02, 0.0);
    for (int i = 0; i < 7; ++i) {
      const double u = uniform(0.0, 1.0);
      if (u < 0.1) q[i] = upper[i] - uniform(0.0, 0.02);       // near or at the upper limit
      else if (u < 0.2) q[i] = lower[i] + uniform(0.0, 0.02);  // near or at the lower limit
      else if (u < 0.22) q[i] = upper[i] + uniform(0.0, 0.01);  // measured beyond it
      else if (u < 0.24) q[i] = lower[i] - uniform(0.0, 0.01);
    }
    const Vector6d v_e = random_twist(1.0, 2.0);
    const double dt = uniform(0.001, 0.1);
    const double gain = uniform(0.0, 10.0);
    const JointVelocityCommand command =
        kinematics_.joint_velocities(q, v_e, {.dt_s = dt, .null_space_gain = gain});
    ASSERT_GE(command.scale, 0.0);
    ASSERT_LE(command.scale, 1.0);
    limited += command.limited ? 1 : 0;
    for (int i = 0; i < 7; ++i) {
      ASSERT_LE(std::abs(command.qdot[i]), max_speed * (1.0 + kRounding)) << "joint " << i + 1;
      const double q_next = q[i] + command.qdot[i] * dt;
      ASSERT_LE(q_next, std::max(upper[i], q[i]) + kRounding) << "joint " << i + 1;
      ASSERT_GE(q_next, std::min(lower[i], q[i]) - kRounding) << "joint " << i + 1;
    }
    // Direction kept: without the null-space term, J·q̇ = s·v_e.
    const JointVelocityCommand task_only =
        kinematics_.joint_velocities(q, v_e, {.dt_s = dt, .null_space_gain = 0.0});
    if (!task_only.damped) {
      ASSERT_LT((kinematics_.jacobian(q) * task_only.qdot - task_only.scale * v_e)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9);
    }
  }
  EXPECT_GT(limited, kSamples / 2) << "the clamp was hardly exercised";
}

// Integrating the command over many steps of a twist that drives the arm into its limits never
// leaves the joint range.
TEST_F(ArmKinematicsTest, IntegratedCommandStaysInsideTheJointRange) {
  const Vector7d& lower = kinematics_.joint_lower_rad();
  const Vector7d& upper = kinematics_.joint_upper_rad();
  for (int run = 0; run < 20; ++run) {
    Vector7d q = random_q(0.5);
    const Vector6d v_e = random_twist(0.3, 0.5);
    const JointVelocityOptions options{.dt_s = 0.02, .null_space_gain = uniform(0.0, 2.0)};
    for (int k = 0; k < 1000; ++k) {
      q += kinematics_.joint_velocities(q, v_e, options).qdot * options.dt_s;
      ASSERT_TRUE(((q - lower).array() >= -1e-12).all() && ((upper - q).array() >= -1e-12).all())
          << "run " << run << " step " << k << ": q = " << q.transpose();
    }
  }
}

// The agent resolves the rates from the parts (one direct kinematics for J and its own tasks):
// J from the link poses, pseudo_inverse, null_space_velocity and limit_rates give joint_velocities'
// command bit for bit, posture task or not, clamped or not.
TEST_F(ArmKinematicsTest, PartsGiveTheSameCommandBitForBit) {
  int limited = 0;
  for (int n = 0; n < kSamples; ++n) {
    const Vector7d q = random_q();
    const Vector6d v_e = random_twist(n % 2 ? 0.5 : 0.01, n % 2 ? 1.0 : 0.01);
    const JointVelocityOptions options{.dt_s = 0.02, .null_space_gain = uniform(0.0, 2.0)};
    std::optional<PostureTask> posture;
    if (n % 3 == 0) posture = PostureTask{random_q(), uniform(0.0, 2.0)};
    const JointVelocityCommand whole = kinematics_.joint_velocities(q, v_e, options, posture);
    const JacobianPseudoInverse inverse =
        pseudo_inverse(ArmKinematics::jacobian(kinematics_.link_poses(q)), options.damping_threshold);
    const JointVelocityCommand parts = kinematics_.limit_rates(
        q, inverse.J_pinv * v_e + inverse.N * kinematics_.null_space_velocity(q, options, posture), options.dt_s);
    ASSERT_EQ(parts.qdot, whole.qdot) << "q = " << q.transpose();
    ASSERT_EQ(parts.scale, whole.scale);
    ASSERT_EQ(parts.limited, whole.limited);
    ASSERT_EQ(inverse.damped, whole.damped);
    limited += whole.limited ? 1 : 0;
  }
  EXPECT_GT(limited, 0) << "the clamp was not exercised";
  // The posture task draws q to its reference at its gain.
  const Vector7d q = random_q(0.1);
  const PostureTask posture{random_q(0.1), 0.7};
  EXPECT_LT((kinematics_.null_space_velocity(q, {}, posture) - 0.7 * (posture.q_ref_rad - q)).norm(), 1e-15);
  EXPECT_THROW(kinematics_.limit_rates(q, Vector7d::Constant(std::nan("")), 0.02), std::invalid_argument);
  EXPECT_THROW(kinematics_.limit_rates(q, Vector7d::Zero(), 0.0), std::invalid_argument);
  EXPECT_THROW(kinematics_.null_space_velocity(q, {}, PostureTask{q, -1.0}), std::invalid_argument);
}

// ---- construction and bad input -----------------------------------------------------------

TEST_F(ArmKinematicsTest, TakesLimitsFromTheScenarioInRadians) {
  EXPECT_NEAR(kinematics_.joint_upper_rad()[2], 160.0 * kDeg, 1e-15);
  EXPECT_NEAR(kinematics_.joint_lower_rad()[6], -160.0 * kDeg, 1e-15);
  EXPECT_NEAR(kinematics_.max_joint_speed_radps(), 60.0 * kDeg, 1e-15);
}

TEST_F(ArmKinematicsTest, RefusesBadTablesLimitsAndInputs) {
  ArmConfig six_rows;
  six_rows.dh.pop_back();
  EXPECT_THROW(ArmKinematics{six_rows}, std::invalid_argument);
  ArmConfig empty_range;
  empty_range.joint_lower_deg[3] = empty_range.joint_upper_deg[3];
  EXPECT_THROW(ArmKinematics{empty_range}, std::invalid_argument);
  ArmConfig no_speed;
  no_speed.max_joint_speed_dps = 0.0;
  EXPECT_THROW(ArmKinematics{no_speed}, std::invalid_argument);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  Vector7d q = Vector7d::Zero();
  q[2] = nan;
  EXPECT_THROW(kinematics_.joint_velocities(q, Vector6d::Zero()), std::invalid_argument);
  Vector6d v_e = Vector6d::Zero();
  v_e[4] = nan;
  EXPECT_THROW(kinematics_.joint_velocities(Vector7d::Zero(), v_e), std::invalid_argument);
  EXPECT_THROW(kinematics_.joint_velocities(Vector7d::Zero(), Vector6d::Zero(), {.dt_s = 0.0}),
               std::invalid_argument);
  EXPECT_THROW(kinematics_.joint_velocities(Vector7d::Zero(), Vector6d::Zero(),
                                            {.null_space_gain = -1.0}),
               std::invalid_argument);
}

}  // namespace
}  // namespace shoal
