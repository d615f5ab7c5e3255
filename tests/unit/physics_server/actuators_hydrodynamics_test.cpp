// The pure pieces under the world: thrusters (saturation, first-order lag), the joint drive
// (static stiffness K whatever the implicit correction, references held at the joint limits),
// hydrostatics (restoring moment ρ·g·V·BG·sin φ) and damping (eq. 17, on the velocity relative
// to the current).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "shoal/physics_server/actuators.hpp"
#include "shoal/physics_server/hydrodynamics.hpp"
#include "test_support.hpp"

namespace shoal::physics {
namespace {

class ActuatorsHydrodynamicsTest : public shoal::test::ShoalTest {};

TEST_F(ActuatorsHydrodynamicsTest, ThrustersSaturateAndFollowAFirstOrderLag) {
  ThrustersConfig config;  // 150 N, 0.2 s, eight thrusters
  ThrusterBank bank(config);
  Eigen::VectorXd command = Eigen::VectorXd::Zero(bank.count());
  command[0] = 100.0;
  command[1] = -400.0;  // beyond the limit
  bank.command(command);
  for (int s = 0; s < 100; ++s) bank.advance(0.002);  // one time constant
  EXPECT_NEAR(bank.thrusts_n()[0], 100.0 * (1.0 - std::exp(-1.0)), 1e-9);
  EXPECT_NEAR(bank.thrusts_n()[1], -150.0 * (1.0 - std::exp(-1.0)), 1e-9);
  EXPECT_THROW(bank.command(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST_F(ActuatorsHydrodynamicsTest, JointDriveKeepsItsStaticStiffnessAndLimits) {
  ArmConfig arm;
  // At rest, deflected by e against an external load K·e: the drive holds exactly −load, with
  // the stiffness of its task (issue 11: the compliant task's soft drives, the others' stiff).
  for (const ArmTask task : {ArmTask::kCompliant, ArmTask::kRigid}) {
    arm.task = task;
    const double K = task == ArmTask::kCompliant ? arm.compliant_stiffness_nm_per_rad : arm.joint_stiffness_nm_per_rad;
    const JointDrives drive(arm, Vector7d::Zero());
    EXPECT_EQ(drive.stiffness(), K);
    const Vector7d q = Vector7d::Constant(-0.01);
    const Vector7d load = Vector7d::Constant(-K * 0.01);
    const Matrix7d A = Matrix7d::Identity() / 0.05;  // uncoupled joints of 0.05 kg·m² each
    const Vector7d tau = drive.torques(q, Vector7d::Zero(), A, load, 0.002);
    EXPECT_TRUE(tau.isApprox(-load, 1e-12)) << to_string(task);
  }
  arm.task = ArmTask::kRigid;
  JointDrives drive(arm, Vector7d::Zero());
  // Commanded speeds are clipped, references stop at the joint limits.
  drive.command(Vector7d::Constant(10.0));
  for (int s = 0; s < 10000; ++s) drive.advance(0.002);
  EXPECT_NEAR(drive.reference_rate()[0], arm.max_joint_speed_dps * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(drive.reference()[0], arm.joint_upper_deg[0] * std::numbers::pi / 180.0, 1e-12);
  // The torque limit.
  const Vector7d far =
      drive.torques(Vector7d::Zero(), Vector7d::Zero(), Matrix7d::Identity(), Vector7d::Zero(), 0.002);
  EXPECT_NEAR(far.maxCoeff(), arm.max_joint_torque_nm, 1e-12);
}

TEST_F(ActuatorsHydrodynamicsTest, RestoringMomentIsRhoGVTimesBGTimesSinRoll) {
  HydroBody body;
  body.dry_mass_kg = 100.0;
  OceanConfig ocean;
  body.volume_m3 = body.dry_mass_kg / ocean.density_kg_m3;  // neutral
  const double bg = 0.05;
  body.p_C_CB = Eigen::Vector3d(0.0, 0.0, -bg);  // above the centre of mass (z down)
  const double phi = 0.3;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const WrenchW w = restoring_wrench(body, R, ocean);
  EXPECT_NEAR(w.force_W.norm(), 0.0, 1e-9);
  // A positive roll is opposed: K = −ρ·g·V·BG·sin φ about x.
  EXPECT_NEAR(w.torque_W.x(), -ocean.density_kg_m3 * ocean.gravity_mps2 * body.volume_m3 * bg *
                                  std::sin(phi),
              1e-9);
}

TEST_F(ActuatorsHydrodynamicsTest, DampingActsOnTheVelocityRelativeToTheCurrent) {
  BodyDamping damping;
  damping.linear << 20.0, 20.0, 20.0, 10.0, 10.0, 10.0;
  damping.quadratic << 150.0, 150.0, 150.0, 20.0, 20.0, 20.0;
  OceanConfig ocean;
  ocean.current_mps = Eigen::Vector3d(0.5, 0.0, 0.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ())
                                .toRotationMatrix();  // heading east
  // Drifting with the current: no drag.
  EXPECT_NEAR(damping_wrench(damping, R, ocean.current_mps, Eigen::Vector3d::Zero(), ocean)
                  .force_W.norm(),
              0.0, 1e-12);
  // At rest in a 0.5 m/s northward current: pushed north by (20 + 150·0.5)·0.5 N.
  const WrenchW w = damping_wrench(damping, R, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), ocean);
  EXPECT_NEAR(w.force_W.x(), (20.0 + 150.0 * 0.5) * 0.5, 1e-9);
  EXPECT_NEAR(w.force_W.y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace shoal::physics
