// The two-stage failsafe (vehicle_agent failsafe.hpp): a stage begins at the first tick whose
// oldest age passes its threshold, hold ends when the information is fresh again, abort is
// latched and climbs at its speed to its depth, stages heard are taken but not passed on,
// and a disabled failsafe never trips. Then the agent: it steers by the held centre and
// announces its own stage in its VehicleState.
#include "shoal/vehicle/failsafe.hpp"

#include <gtest/gtest.h>

#include "shoal/common/acoustic_codec.hpp"
#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/vehicle/vehicle_agent.hpp"
#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

class FailsafeTest : public test::ShoalTest {
 protected:
  // The default schedule's cycle is 5 s for 5 nodes of 1 s slots.
  Scenario scenario_ = load_scenario_from_string(
      "name: failsafe-test\n"
      "failsafe: {enabled: true, hold_after_missed_cycles: 1, abort_after_missed_cycles: 3, ascent_speed_mps: 0.5, abort_depth_m: 8}\n"
      "comms: {schedule: {cycle_s: 5}}\n",
      "inline");

  // An estimate at t_s whose G_d was last heard at t_gd_s, world fix at t_fix_s, peers at t_peer_s.
  LocalisationEstimate estimate(double t_s, double t_gd_s, double t_fix_s = -1, double t_peer_s = -1) const {
    LocalisationEstimate e;
    e.t_s = t_s;
    e.p_W_Gd = {Eigen::Vector3d(t_s * 0.15, 0.0, 10.0), t_s - t_gd_s};
    e.v_W_Gd = Eigen::Vector3d(0.15, 0.0, 0.0);
    e.p_W_V = {Eigen::Vector3d(t_s * 0.15, 1.0, 10.0), t_s - (t_fix_s < 0 ? t_s : t_fix_s)};
    for (int j = 1; j < scenario_.vehicles.count; ++j) {
      PeerEstimate peer;
      peer.index = j;
      peer.p_obj_V.value = peer.d_W.value = peer.p_W_V.value = Eigen::Vector3d::Zero();
      peer.p_obj_V.age_s = t_s - (t_peer_s < 0 ? t_s : t_peer_s);
      peer.d_W.age_s = 0.0;
      e.peers.push_back(peer);
    }
    return e;
  }
};

// One missed cycle of 5 s: older than 2 cycles; three: older than 4.
TEST_F(FailsafeTest, ThresholdsCountMissedCyclesOfTheSchedule) {
  const Failsafe failsafe(scenario_, 0);
  EXPECT_DOUBLE_EQ(failsafe.hold_after_s(), 10.0);
  EXPECT_DOUBLE_EQ(failsafe.abort_after_s(), 20.0);
}

TEST_F(FailsafeTest, StagesBeginAtTheFirstTickPastEachThreshold) {
  Failsafe failsafe(scenario_, 0);
  const double tick_s = scenario_.run.tick_s;
  std::optional<double> hold_t, abort_t;
  for (int k = 0; k <= 2000; ++k) {  // G_d last heard at t = 3 s, never again
    const double t_s = k * tick_s;
    const FailsafeStatus status = failsafe.update(t_s, estimate(t_s, std::min(t_s, 3.0)));
    if (!hold_t && status.stage == FailsafeStage::kHold) hold_t = t_s;
    if (!abort_t && status.stage == FailsafeStage::kAbort) {
      abort_t = t_s;
      EXPECT_EQ(status.cause, FailsafeCause::kGdAge);
      EXPECT_EQ(status.own, FailsafeStage::kAbort);
    }
  }
  ASSERT_TRUE(hold_t && abort_t);
  EXPECT_GT(*hold_t - 3.0, 10.0);
  EXPECT_LE(*hold_t - 3.0, 10.0 + tick_s + 1e-9);
  EXPECT_GT(*abort_t - 3.0, 20.0);
  EXPECT_LE(*abort_t - 3.0, 20.0 + tick_s + 1e-9);
}

TEST_F(FailsafeTest, HoldKeepsTheCentreOfItsFirstTickAndEndsWhenFresh) {
  Failsafe failsafe(scenario_, 0);
  const FailsafeStatus first = failsafe.update(14.0, estimate(14.0, 3.0));  // 11 s old
  ASSERT_EQ(first.stage, FailsafeStage::kHold);
  EXPECT_EQ(first.p_W_Gd, estimate(14.0, 3.0).p_W_Gd.value);
  EXPECT_EQ(first.v_W_Gd, Eigen::Vector3d::Zero());
  const FailsafeStatus later = failsafe.update(16.0, estimate(16.0, 3.0));
  EXPECT_EQ(later.p_W_Gd, first.p_W_Gd) << "the held centre does not move";
  const FailsafeStatus fresh = failsafe.update(17.0, estimate(17.0, 16.5));
  EXPECT_EQ(fresh.stage, FailsafeStage::kNone);
  EXPECT_EQ(fresh.cause, FailsafeCause::kNone);
}

TEST_F(FailsafeTest, TheOldestInformationNamesTheCause) {
  Failsafe world_fix(scenario_, 0);
  EXPECT_EQ(world_fix.update(20.0, estimate(20.0, 19.0, 5.0)).cause, FailsafeCause::kWorldFixAge);
  Failsafe peer(scenario_, 0);
  const FailsafeStatus status = peer.update(20.0, estimate(20.0, 19.0, 19.0, 4.0));
  EXPECT_EQ(status.cause, FailsafeCause::kPeerAge);
  EXPECT_EQ(status.stage, FailsafeStage::kHold);
  EXPECT_DOUBLE_EQ(status.oldest_age_s, 16.0);
}

TEST_F(FailsafeTest, AbortIsLatchedAndClimbsToItsDepth) {
  Failsafe failsafe(scenario_, 0);
  failsafe.update(14.0, estimate(14.0, 3.0));                       // hold at x = 2.1, z = 10
  const FailsafeStatus begun = failsafe.update(24.0, estimate(24.0, 3.0));  // 21 s old
  ASSERT_EQ(begun.stage, FailsafeStage::kAbort);
  EXPECT_NEAR(begun.p_W_Gd.x(), 14.0 * 0.15, 1e-12) << "the ascent starts where hold stopped";
  EXPECT_DOUBLE_EQ(begun.p_W_Gd.z(), 10.0);
  EXPECT_DOUBLE_EQ(begun.v_W_Gd.z(), -0.5);
  const FailsafeStatus climbing = failsafe.update(26.0, estimate(26.0, 25.9));  // fresh again
  EXPECT_EQ(climbing.stage, FailsafeStage::kAbort) << "an abort is not left";
  EXPECT_DOUBLE_EQ(climbing.p_W_Gd.z(), 9.0);
  const FailsafeStatus top = failsafe.update(40.0, estimate(40.0, 39.9));
  EXPECT_DOUBLE_EQ(top.p_W_Gd.z(), 8.0);
  EXPECT_DOUBLE_EQ(top.v_W_Gd.z(), 0.0) << "the ascent ends at abort_depth_m";
}

TEST_F(FailsafeTest, AStageHeardIsTakenButNotAnnounced) {
  Failsafe failsafe(scenario_, 0);
  failsafe.hear(2, FailsafeStage::kHold, 5.0);
  const FailsafeStatus status = failsafe.update(6.0, estimate(6.0, 5.0));
  EXPECT_EQ(status.stage, FailsafeStage::kHold);
  EXPECT_EQ(status.cause, FailsafeCause::kPeerStage);
  EXPECT_EQ(status.peer, 2);
  EXPECT_EQ(failsafe.own_stage(), FailsafeStage::kNone) << "only the own stage is announced";
  failsafe.hear(2, FailsafeStage::kAbort, 4.0);  // older than the one held: ignored
  EXPECT_EQ(failsafe.update(7.0, estimate(7.0, 6.0)).stage, FailsafeStage::kHold);
  failsafe.hear(2, FailsafeStage::kNone, 10.0);
  EXPECT_EQ(failsafe.update(11.0, estimate(11.0, 10.0)).stage, FailsafeStage::kNone);
  failsafe.hear(3, FailsafeStage::kAbort, 12.0);
  failsafe.hear(3, FailsafeStage::kNone, 13.0);
  EXPECT_EQ(failsafe.update(14.0, estimate(14.0, 13.0)).stage, FailsafeStage::kAbort) << "an abort heard stays";
}

TEST_F(FailsafeTest, DisabledNeverTrips) {
  Scenario off = scenario_;
  off.failsafe.enabled = false;
  Failsafe failsafe(off, 0);
  failsafe.hear(1, FailsafeStage::kAbort, 1.0);
  EXPECT_EQ(failsafe.update(100.0, estimate(100.0, 0.0, 0.0, 0.0)).stage, FailsafeStage::kNone);
}

// The agent cut off from every broadcast: it holds past 2 cycles (1 missed), steers towards the held
// centre (G_d's feed-forward gone), and its VehicleState says so.
TEST_F(FailsafeTest, TheAgentSteersByTheHeldCentreAndAnnouncesItsStage) {
  scenario_.control.mode = ControlMode::kGuidance;
  VehicleAgent agent(scenario_, 0);
  const double tick_s = scenario_.run.tick_s;
  std::optional<VehicleOutputs> holding;
  std::vector<comms::ModemFrame> frames;
  for (lockstep::TickIndex k = 0; k * tick_s <= 15.0; ++k) {
    VehicleInputs in;
    in.sensors.imu_fresh = true;
    in.sensors.rpy_W_V = Eigen::Vector3d(0, 0, initial_heading_rad(scenario_.track));
    in.sensors.dvl_fresh = true;
    in.sensors.joints_fresh = true;
    VehicleOutputs out = agent.step(k, in);
    if (k * tick_s > 10.0 + tick_s) {
      for (auto& frame : out.frames) frames.push_back(frame);
      if (!holding) holding = out;
    }
  }
  ASSERT_TRUE(holding);
  EXPECT_EQ(holding->diag.failsafe.stage, FailsafeStage::kHold);
  EXPECT_EQ(holding->diag.failsafe.own, FailsafeStage::kHold);
  EXPECT_EQ(holding->diag.failsafe.v_W_Gd, Eigen::Vector3d::Zero());
  const AgentOutputFrame output = agent_output(1, *holding);
  EXPECT_EQ(output.diag.failsafe_stage, 1);
  EXPECT_EQ(output.diag.failsafe_cause, static_cast<int>(FailsafeCause::kGdAge));
  ASSERT_FALSE(frames.empty()) << "v0's slot comes once every 5 s";
  const DecodeResult decoded = decode(frames.back().payload, CodecConfig{});
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(std::get<VehicleState>(*decoded.message).failsafe_stage, 1);
}

}  // namespace
}  // namespace shoal::vehicle
