// Thrust allocation τ = H·S: H built from the layout, the round trip of a wrench within the
// thrusters' limits (exact and minimum-norm), a wrench beyond them scaled as a whole by one
// factor with its direction kept, and layouts without 6-DOF authority refused.
#include "shoal/common/thruster_allocation.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/common/yaml_reader.hpp"
#include "test_support.hpp"

namespace shoal {
namespace {

constexpr int kSamples = 1000;

class ThrusterAllocationTest : public test::ShoalTest {
 protected:
  ThrustersConfig thrusters_;  // the scenario default: eight thrusters, 150 N each
  ThrusterAllocator allocator_{thrusters_};
  std::mt19937_64 rng_{20160218};

  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }
  Vector6d random_wrench(double force_n, double moment_nm) {
    Vector6d tau;
    for (int i = 0; i < 3; ++i) tau[i] = uniform(-force_n, force_n);
    for (int i = 3; i < 6; ++i) tau[i] = uniform(-moment_nm, moment_nm);
    return tau;
  }
  // H of the default layout written column by column here, independently of the library.
  static Matrix6Xd reference_H(const std::vector<ThrusterConfig>& layout) {
    Matrix6Xd H(6, static_cast<Eigen::Index>(layout.size()));
    for (std::size_t j = 0; j < layout.size(); ++j) {
      const Eigen::Vector3d u = layout[j].direction / layout[j].direction.norm();
      const Eigen::Vector3d& p = layout[j].position_m;
      H.col(static_cast<Eigen::Index>(j)) << u.x(), u.y(), u.z(),  //
          p.y() * u.z() - p.z() * u.y(),                           // roll K
          p.z() * u.x() - p.x() * u.z(),                           // pitch M
          p.x() * u.y() - p.y() * u.x();                           // yaw N
    }
    return H;
  }
  // The minimum-norm solution Hᵀ(H·Hᵀ)⁻¹τ, by the normal equations.
  static Eigen::VectorXd reference_min_norm(const Matrix6Xd& H, const Vector6d& tau) {
    const Eigen::Matrix<double, 6, 6> HHt = H * H.transpose();
    return H.transpose() * HHt.inverse() * tau;
  }
};

// ---- the layout matrix H ------------------------------------------------------------------

TEST_F(ThrusterAllocationTest, LayoutMatrixHasOneColumnPerThruster) {
  const Matrix6Xd H = thruster_matrix(thrusters_.layout);
  ASSERT_EQ(H.cols(), 8);
  EXPECT_LT((H - reference_H(thrusters_.layout)).cwiseAbs().maxCoeff(), 1e-15);
  // By hand: the vertical thruster at (0.3, −0.25, 0) pushing down (+z, SNAME) gives heave
  // +1 N/N, a roll moment p_y·1 = −0.25 N·m/N and a pitch moment −p_x·1 = −0.3 N·m/N.
  Vector6d column_4;
  column_4 << 0.0, 0.0, 1.0, -0.25, -0.3, 0.0;
  EXPECT_LT((H.col(4) - column_4).norm(), 1e-15);
  // Directions are normalised: a thruster given as (2, 0, 0) at (0, 0.5, 0) is unit surge with
  // a yaw moment −0.5.
  const Matrix6Xd H_one = thruster_matrix({{Eigen::Vector3d(0.0, 0.5, 0.0),
                                            Eigen::Vector3d(2.0, 0.0, 0.0)}});
  Vector6d surge;
  surge << 1.0, 0.0, 0.0, 0.0, 0.0, -0.5;
  EXPECT_LT((H_one.col(0) - surge).norm(), 1e-15);
}

// ---- allocation ---------------------------------------------------------------------------

// Within the limits: thrusts → wrench again exactly, and the thrusts are the minimum-norm ones.
TEST_F(ThrusterAllocationTest, WrenchWithinLimitsRoundTrips) {
  const Matrix6Xd H = reference_H(thrusters_.layout);
  for (int n = 0; n < kSamples; ++n) {
    // A random direction, then a size that keeps every minimum-norm thrust within 0–99 % of
    // the limit (found with the test's own H⁺).
    Vector6d tau = random_wrench(1.0, 1.0);
    tau *= uniform(0.0, 0.99) * thrusters_.max_thrust_n /
           reference_min_norm(H, tau).cwiseAbs().maxCoeff();
    const ThrustAllocation allocation = allocator_.allocate(tau);
    ASSERT_FALSE(allocation.saturated);
    ASSERT_EQ(allocation.scale, 1.0);
    ASSERT_EQ(allocation.thrusts_n.size(), 8);
    ASSERT_LT((H * allocation.thrusts_n - tau).cwiseAbs().maxCoeff(), 1e-9) << tau.transpose();
    ASSERT_LT((allocator_.wrench(allocation.thrusts_n) - tau).cwiseAbs().maxCoeff(), 1e-9);
    ASSERT_LT((allocation.thrusts_n - reference_min_norm(H, tau)).cwiseAbs().maxCoeff(), 1e-9);
    // Minimum norm: nothing along the kernel of H.
    const Eigen::MatrixXd kernel = Eigen::FullPivLU<Eigen::MatrixXd>(H).kernel();
    ASSERT_LT((kernel.transpose() * allocation.thrusts_n).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// Beyond the limits: H·S = s·τ with one s in (0, 1), the direction of τ kept, every thrust
// within its limit and the most loaded one at it. Also with a different limit per thruster.
TEST_F(ThrusterAllocationTest, WrenchBeyondLimitsIsScaledAsAWhole) {
  const Matrix6Xd H = reference_H(thrusters_.layout);
  Eigen::VectorXd uneven_limits(8);
  uneven_limits << 150.0, 120.0, 150.0, 90.0, 60.0, 150.0, 100.0, 150.0;
  const ThrusterAllocator uneven(H, uneven_limits);
  for (const ThrusterAllocator* allocator : {&std::as_const(allocator_), &uneven}) {
    const Eigen::VectorXd& limits = allocator->max_thrust_n();
    for (int n = 0; n < kSamples; ++n) {
      Vector6d tau = random_wrench(1.0, 1.0);
      // 1.01 to 20 times the largest wrench of that direction the thrusters can give.
      tau *= uniform(1.01, 20.0) /
             (reference_min_norm(H, tau).array() / limits.array()).abs().maxCoeff();
      const ThrustAllocation allocation = allocator->allocate(tau);
      ASSERT_TRUE(allocation.saturated);
      ASSERT_GT(allocation.scale, 0.0);
      ASSERT_LT(allocation.scale, 1.0);
      const Vector6d tau_out = H * allocation.thrusts_n;
      ASSERT_LT((tau_out - allocation.scale * tau).cwiseAbs().maxCoeff(), 1e-9);
      ASSERT_LT((tau_out.normalized() - tau.normalized()).cwiseAbs().maxCoeff(), 1e-9);
      ASSERT_TRUE((allocation.thrusts_n.array().abs() <= limits.array()).all())
          << allocation.thrusts_n.transpose();
      ASSERT_NEAR((allocation.thrusts_n.array().abs() / limits.array()).maxCoeff(), 1.0, 1e-12);
    }
  }
}

TEST_F(ThrusterAllocationTest, ZeroWrenchGivesZeroThrust) {
  const ThrustAllocation allocation = allocator_.allocate(Vector6d::Zero());
  EXPECT_EQ(allocation.thrusts_n, Eigen::VectorXd::Zero(8));
  EXPECT_EQ(allocation.scale, 1.0);
  EXPECT_FALSE(allocation.saturated);
}

// ---- 6-DOF authority ----------------------------------------------------------------------

TEST_F(ThrusterAllocationTest, RankCheckRejectsLayoutsWithout6DofAuthority) {
  EXPECT_EQ(thruster_matrix_rank(thruster_matrix(default_thruster_layout())), 6);
  EXPECT_TRUE(has_full_authority(default_thruster_layout()));

  // The four horizontal thrusters alone: no heave, roll or pitch (rank 3).
  const std::vector<ThrusterConfig> full = default_thruster_layout();
  const std::vector<ThrusterConfig> horizontal(full.begin(), full.begin() + 4);
  EXPECT_EQ(thruster_matrix_rank(thruster_matrix(horizontal)), 3);
  // Eight thrusters, but the verticals all on the centreline: no roll moment (rank 5).
  std::vector<ThrusterConfig> no_roll = full;
  for (std::size_t j = 4; j < 8; ++j) no_roll[j].position_m.y() = 0.0;
  EXPECT_EQ(thruster_matrix_rank(thruster_matrix(no_roll)), 5);
  // Fewer than six thrusters can never span the six DOFs.
  const std::vector<ThrusterConfig> five(full.begin(), full.begin() + 5);
  EXPECT_LT(thruster_matrix_rank(thruster_matrix(five)), 6);
  EXPECT_EQ(thruster_matrix_rank(thruster_matrix({})), 0);

  for (const std::vector<ThrusterConfig>& layout : {horizontal, no_roll, five}) {
    EXPECT_FALSE(has_full_authority(layout));
    ThrustersConfig config;
    config.layout = layout;
    EXPECT_THROW(ThrusterAllocator{config}, std::invalid_argument);
    // The scenario loader agrees.
    Scenario scenario;
    scenario.vehicles.thrusters.layout = layout;
    EXPECT_THROW(validated_scenario(scenario), ConfigError);
  }
}

TEST_F(ThrusterAllocationTest, RefusesBadLayoutsLimitsAndWrenches) {
  std::vector<ThrusterConfig> zero_direction = default_thruster_layout();
  zero_direction[2].direction = Eigen::Vector3d::Zero();
  EXPECT_THROW(thruster_matrix(zero_direction), std::invalid_argument);
  const Matrix6Xd H = thruster_matrix(default_thruster_layout());
  EXPECT_THROW(ThrusterAllocator(H, Eigen::VectorXd::Constant(7, 150.0)), std::invalid_argument);
  EXPECT_THROW(ThrusterAllocator(H, Eigen::VectorXd::Zero(8)), std::invalid_argument);
  Vector6d tau = Vector6d::Zero();
  tau[3] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(allocator_.allocate(tau), std::invalid_argument);
}

}  // namespace
}  // namespace shoal
