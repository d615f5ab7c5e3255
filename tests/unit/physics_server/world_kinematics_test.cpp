// The Bullet multibody of an I-AUV against common's DH kinematics (Table 2, standard DH): for
// 1,000 random joint configurations on a randomly placed hull, every link frame Bullet holds
// matches X_W_V·X_V_B·X_B_Li(q) within 1e-6 m and 1e-6 rad.
#include <gtest/gtest.h>

#include <random>

#include "scenarios.hpp"
#include "shoal/common/arm_kinematics.hpp"
#include "shoal/physics_server/world.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

class WorldKinematicsTest : public shoal::test::ShoalTest {};

TEST_F(WorldKinematicsTest, EveryLinkPoseMatchesDhKinematicsForRandomConfigurations) {
  const Scenario scenario = test::single_vehicle_scenario();
  World world(scenario, test::free_vehicles());
  const ArmKinematics kinematics(scenario.vehicles.arm);
  const Eigen::Isometry3d X_V_B = to_isometry(scenario.vehicles.arm.mount);

  std::mt19937_64 rng(20260613);
  std::uniform_real_distribution<double> angle(-2.79, 2.79);  // ±160°
  std::uniform_real_distribution<double> offset(-5.0, 5.0);
  double worst_position_m = 0.0;
  double worst_angle_rad = 0.0;
  for (int sample = 0; sample < 1000; ++sample) {
    Vector7d q;
    for (int j = 0; j < 7; ++j) q[j] = angle(rng);
    Eigen::Isometry3d X_W_V = Eigen::Isometry3d::Identity();
    X_W_V.linear() = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(angle(rng) / 4.0, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
    X_W_V.translation() = Eigen::Vector3d(offset(rng), offset(rng), 10.0 + offset(rng));
    world.set_vehicle_state(0, X_W_V, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    world.set_joint_positions(0, q);

    const auto X_B_L = kinematics.link_poses(q);
    const auto X_W_L_bullet = world.link_poses(0);
    for (int i = 0; i < 7; ++i) {
      const Eigen::Isometry3d expected = X_W_V * X_V_B * X_B_L[static_cast<std::size_t>(i)];
      const Eigen::Isometry3d& actual = X_W_L_bullet[static_cast<std::size_t>(i)];
      const double dp = (actual.translation() - expected.translation()).norm();
      const double da =
          Eigen::AngleAxisd(actual.linear().transpose() * expected.linear()).angle();
      worst_position_m = std::max(worst_position_m, dp);
      worst_angle_rad = std::max(worst_angle_rad, da);
      ASSERT_LT(dp, 1e-6) << "sample " << sample << " link " << i + 1;
      ASSERT_LT(da, 1e-6) << "sample " << sample << " link " << i + 1;
    }
  }
  RecordProperty("worst_position_m", std::to_string(worst_position_m));
  RecordProperty("worst_angle_rad", std::to_string(worst_angle_rad));
  std::printf("worst link error over 1000 configurations: %.3g m, %.3g rad\n", worst_position_m,
              worst_angle_rad);
}

TEST_F(WorldKinematicsTest, JointAnglesReadBackAsSet) {
  const Scenario scenario = test::single_vehicle_scenario();
  World world(scenario, test::free_vehicles());
  Vector7d q;
  q << 0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  world.set_joint_positions(0, q);
  EXPECT_TRUE(world.q(0).isApprox(q, 1e-15));
  EXPECT_TRUE(world.qdot(0).isZero());
}

}  // namespace
}  // namespace shoal::physics
