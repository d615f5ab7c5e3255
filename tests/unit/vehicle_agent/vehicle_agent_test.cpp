// The vehicle agent's step core: thrusts that make the wrench it asked for, an attitude PID
// that restores, an arm task the joints carry out exactly, its state sent only in its TDMA
// slot, and malformed frames rejected and counted.
#include "shoal/vehicle/vehicle_agent.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <random>

#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/common/acoustic/tdma.hpp"
#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

class VehicleAgentTest : public test::ShoalTest {
 protected:
  Scenario scenario_ = load_scenario_from_string("name: agent-test\n", "inline");
  // A well-conditioned posture (σ_min of J ≈ 0.043, above the damping threshold).
  Vector7d q_ = (Vector7d() << 0.3, 0.8, -0.2, -1.2, 0.4, 0.9, 0.1).finished();

  VehicleInputs inputs(const Eigen::Vector3d& rpy = Eigen::Vector3d::Zero()) const {
    VehicleInputs in;
    in.sensors.imu_fresh = true;
    in.sensors.rpy_W_V = rpy;
    in.sensors.rpy_W_V.z() += initial_heading_rad(scenario_.track);
    in.sensors.dvl_fresh = true;
    in.sensors.v_V = Eigen::Vector3d(0.15, 0.0, 0.0);
    in.sensors.joints_fresh = true;
    in.sensors.q = q_;
    return in;
  }
};

TEST_F(VehicleAgentTest, ThrustsMakeTheWrenchItAskedFor) {
  VehicleAgent agent(scenario_, 0);
  const ThrusterAllocator allocator(scenario_.vehicles.thrusters);
  for (lockstep::TickIndex k = 0; k < 50; ++k) {
    const auto out = agent.step(k, inputs(Eigen::Vector3d(0.05, -0.03, 0.1)));
    ASSERT_EQ(out.thrusts_n.size(), static_cast<Eigen::Index>(scenario_.vehicles.thrusters.layout.size()));
    const Vector6d made = allocator.wrench(out.thrusts_n);
    EXPECT_LT((made - out.diag.thrust_scale * out.diag.wrench_V).norm(), 1e-9 * (1 + out.diag.wrench_V.norm()));
    // The force part is the potential field's total, turned from W into V.
    const Eigen::Matrix3d R_W_V = out.diag.estimate.R_W_obj.value * out.diag.estimate.X_obj_V.value.linear();
    EXPECT_LT((out.diag.wrench_V.head<3>() - R_W_V.transpose() * out.diag.forces.total).norm(), 1e-9 * (1 + out.diag.forces.total.norm()));
  }
}

TEST_F(VehicleAgentTest, AttitudePidRestores) {
  const auto moment = [&](const Eigen::Vector3d& rpy, const Eigen::Vector3d& w_V) {
    VehicleAgent agent(scenario_, 0);
    auto in = inputs(rpy);
    in.sensors.w_V = w_V;
    return Eigen::Vector3d(agent.step(0, in).diag.wrench_V.tail<3>());
  };
  EXPECT_LT(moment({0.1, 0, 0}, Eigen::Vector3d::Zero()).x(), 0);   // rolled to starboard → back
  EXPECT_LT(moment({0, 0.1, 0}, Eigen::Vector3d::Zero()).y(), 0);   // pitched up → down
  EXPECT_LT(moment({0, 0, 0.2}, Eigen::Vector3d::Zero()).z(), 0);   // yawed right of the track → left
  EXPECT_GT(moment({0, 0, -0.2}, Eigen::Vector3d::Zero()).z(), 0);
  EXPECT_NEAR(moment({0, 0, 0}, Eigen::Vector3d::Zero()).norm(), 0, 1e-12);
  // The rate term damps: rolling to starboard adds a moment against it.
  EXPECT_LT(moment({0, 0, 0}, {0.5, 0, 0}).x(), 0);
  // Yaw error wraps: 350° off is 10° the other way.
  EXPECT_GT(moment({0, 0, 2 * std::numbers::pi - 0.17}, Eigen::Vector3d::Zero()).z(), 0);
}

TEST_F(VehicleAgentTest, ArmCarriesOutItsTaskExactly) {
  VehicleAgent agent(scenario_, 0);
  const ArmKinematics arm(scenario_.vehicles.arm);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> rate(0.0, 0.05);
  for (lockstep::TickIndex k = 0; k < 20; ++k) {
    auto in = inputs();
    in.sensors.w_V = Eigen::Vector3d(rate(rng), rate(rng), rate(rng));
    const auto out = agent.step(k, in);
    ASSERT_FALSE(out.diag.joints_limited);
    ASSERT_FALSE(out.diag.arm_near_singular);
    EXPECT_GT(out.diag.v_e_B.norm(), 0.0);
    // J q' = v_e: the null-space term moves no end-effector (DESIGN.md, "The arm").
    EXPECT_LT((arm.jacobian(q_) * out.joint_velocity_radps - out.diag.v_e_B).norm(), 1e-9);
  }
  VehicleAgentOptions zero;
  zero.null_space_gain = 0;
  Scenario springy_scenario = scenario_;
  springy_scenario.vehicles.arm.task = ArmTask::kZero;
  VehicleAgent springy(springy_scenario, 0, zero);
  const auto out = springy.step(0, inputs());
  EXPECT_EQ(out.diag.v_e_B.norm(), 0.0);
  EXPECT_EQ(out.joint_velocity_radps.norm(), 0.0);
}

// control.transport.arm_object_clearance_m: the rear starboard vehicle (index 3) at the physics'
// start posture is clear by 0.2 m (shoulder and wrist), so the task sleeps and the command is the
// key-off command bit for bit; with its folded elbow swung down onto the object's top face the
// task lifts it, off the end-effector's task (J·Δq̇ = 0 at this exact fold). The key is validated.
TEST_F(VehicleAgentTest, ArmClearanceActsOnlyNearTheObject) {
  const auto transport = [](double clearance_m) {
    return load_scenario_from_string("name: agent-clearance-test\n"
                                     "control: {mode: guidance, transport: {enabled: true, arm_object_clearance_m: " +
                                         std::to_string(clearance_m) + "}}\n",
                                     "inline");
  };
  constexpr double kDeg = std::numbers::pi / 180.0;
  Vector7d start;
  start << 0.0, -45.0, 0.0, 90.0, 0.0, -45.0, 0.0;
  start *= kDeg;
  Vector7d elbow_down = start;  // the fold swung about the wrist on the shoulder: same grasp
  elbow_down[1] = 45.0 * kDeg;
  elbow_down[5] = -135.0 * kDeg;
  const ArmKinematics arm(scenario_.vehicles.arm);
  for (const Vector7d& q : {start, elbow_down}) {
    VehicleAgent off(transport(0.0), 3);
    VehicleAgent on(transport(0.15), 3);
    auto in = inputs();
    in.sensors.q = q;
    const VehicleOutputs out_off = off.step(0, in);
    const VehicleOutputs out_on = on.step(0, in);
    EXPECT_EQ(out_off.diag.arm_object_clearance_m, std::numeric_limits<double>::infinity());
    const Vector7d change = out_on.joint_velocity_radps - out_off.joint_velocity_radps;
    if (q == start) {
      EXPECT_NEAR(out_on.diag.arm_object_clearance_m, 0.2, 1e-9);
      EXPECT_EQ(change, Vector7d::Zero());
    } else {
      EXPECT_LT(out_on.diag.arm_object_clearance_m, 0.0);  // the elbow housing in the top face
      EXPECT_GT(change.norm(), 0.01);
      EXPECT_LT((arm.jacobian(q) * change).norm(), 1e-9);
      // the elbow (L3's origin) rises, away from the top face (−z in B: level vehicle and object)
      const Eigen::Vector3d p_B_E = arm.link_poses(q)[2].translation();
      const Eigen::Vector3d p_B_E_next = arm.link_poses(q + 0.02 * change)[2].translation();
      EXPECT_LT(p_B_E_next.z(), p_B_E.z());
    }
  }
  EXPECT_THROW(transport(-0.1), std::exception);
  EXPECT_EQ(Scenario{}.control.transport.arm_object_clearance_m, 0.15);
}

TEST_F(VehicleAgentTest, SendsItsStateOnlyInItsSlotOncePerSlot) {
  const int index = 2;
  VehicleAgent agent(scenario_, index);
  const std::string node = comms::node_name(static_cast<comms::NodeId>(index + 1));
  const double tick = scenario_.run.tick_s;
  const double air = air_time_s(scenario_.comms.modem, static_cast<int>(kVehicleStateFrameBytes));
  const auto ticks = static_cast<lockstep::TickIndex>(2.5 * scenario_.comms.schedule.cycle_s / tick);
  std::optional<double> last_slot;
  int sent = 0;
  for (lockstep::TickIndex k = 0; k < ticks; ++k) {
    const auto out = agent.step(k, inputs());
    for (const auto& frame : out.frames) {
      const double t_tx = (k + 1) * tick;
      EXPECT_TRUE(comms::may_transmit(scenario_.comms, node, t_tx, air)) << "sent outside its slot at tick " << k;
      const auto slot = comms::slot_start_s(scenario_.comms.schedule, node, t_tx);
      ASSERT_TRUE(slot.has_value());
      EXPECT_TRUE(!last_slot || *slot > *last_slot + 1e-9) << "twice in one slot at tick " << k;
      last_slot = slot;
      EXPECT_EQ(frame.src, index + 1);
      const auto decoded = decode(frame.payload, CodecConfig{});
      ASSERT_TRUE(decoded.ok());
      const auto& state = std::get<VehicleState>(*decoded.message);
      EXPECT_EQ(state.sender_id, index + 1);
      EXPECT_LT((state.p_obj_V - out.diag.estimate.X_obj_V.value.translation()).norm(), 1e-3);
      ++sent;
    }
  }
  EXPECT_EQ(sent, 2) << "one state per TDMA cycle over 2.5 cycles (ticks 0.." << ticks << ")";
}

TEST_F(VehicleAgentTest, HearsPeersAndRejectsMalformedFrames) {
  VehicleAgent agent(scenario_, 0);
  agent.step(0, inputs());
  auto in = inputs();
  VehicleState peer;
  peer.sender_id = 2;  // vehicle index 1
  peer.p_obj_V = Eigen::Vector3d(1.0, 1.5, -0.9);
  peer.t_s = 0.01;
  comms::Delivery good;
  good.frame.src = 2;
  good.frame.payload = encode(peer, CodecConfig{});
  comms::Delivery garbage;
  garbage.frame.src = 3;
  garbage.frame.payload = {1, 2, 3};
  comms::Delivery self = good;  // a frame claiming to be from this vehicle
  VehicleState me = peer;
  me.sender_id = 1;
  self.frame.payload = encode(me, CodecConfig{});
  in.deliveries = {good, garbage, self};
  const auto out = agent.step(1, in);
  EXPECT_EQ(out.diag.frames_rejected, 2u);
  bool heard = false;
  for (const auto& p : out.diag.estimate.peers) {
    if (p.index == 1) {
      heard = p.source == EstimateSource::kMessage && (p.p_obj_V.value - peer.p_obj_V).norm() < 1e-3;
    }
  }
  EXPECT_TRUE(heard);
}

}  // namespace
}  // namespace shoal::vehicle
