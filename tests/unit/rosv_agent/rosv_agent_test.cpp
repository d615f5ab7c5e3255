// The ROSV agent's core (DESIGN.md, "Who knows the world position", "G_d"; issue 5, "ROSV
// agent"): its broadcast carries G_d (eq. 14) and p_W_ref (eq. 13) within the configured
// GPS, heading and USBL noise of a truth built here; it speaks only in its TDMA slot, once
// per slot; its velocity command follows the track; bad sensor values are refused.
//
// Truths are built by hand (hand-computed track points, a kinematic ROSV integrated here the
// way physics moves it), never by the agent's own functions; the noise is added here from the
// scenario's sigmas with a seeded stream.
#include "shoal/rosv/rosv_agent.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "shoal/common/acoustic/random_stream.hpp"
#include "shoal/common/acoustic/tdma.hpp"
#include "shoal/common/acoustic_codec.hpp"
#include "test_support.hpp"

namespace shoal::rosv {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The codec's rounding: half a step of 1 mm, 1 mm/s, 1 ms (common/acoustic_codec.hpp).
constexpr double kPositionResolution_m = 0.5e-3 + 1e-9;
constexpr double kVelocityResolution_mps = 0.5e-3 + 1e-9;
constexpr double kTimeResolution_s = 0.5e-3 + 1e-9;

// A ROSV slot of 3 s (room for many transmission starts) at the start of a 7 s cycle.
const std::string kLongRosvSlot =
    "comms:\n  schedule:\n    slots:\n"
    "      - {node: rosv, start_s: 0, length_s: 3}\n"
    "      - {node: v0, start_s: 3, length_s: 1}\n"
    "      - {node: v1, start_s: 4, length_s: 1}\n"
    "      - {node: v2, start_s: 5, length_s: 1}\n"
    "      - {node: v3, start_s: 6, length_s: 1}\n";

Scenario scenario(const std::string& yaml) {
  return load_scenario_from_string(yaml, "scenario.yaml");
}

Eigen::Matrix3d Rz(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Standard normal draws from a seeded stream (Box–Muller), the same on every build.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : stream_(seed, "test", "rosv_agent/noise") {}
  double operator()() {
    const double u1 = 1.0 - stream_.uniform();  // (0, 1]
    const double u2 = stream_.uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * stream_.uniform(); }

 private:
  RandomStream stream_;
};

// What the sensors of a ROSV at p_W_rosv with heading ψ report, all fresh, without noise.
RosvSensorFrame exact_sensors(const Eigen::Vector3d& p_W_rosv, double heading_rad,
                               const Eigen::Vector3d& p_W_ref) {
  RosvSensorFrame s;
  s.gps_fresh = s.heading_fresh = s.usbl_fresh = true;
  s.p_W_gps = p_W_rosv;
  s.heading_rad = heading_rad;
  s.p_R_ref = Rz(heading_rad).transpose() * (p_W_ref - p_W_rosv);
  return s;
}

RosvBroadcast decode_broadcast(const comms::ModemFrame& frame) {
  const DecodeResult result = decode(frame.payload, CodecConfig{});
  EXPECT_TRUE(result.ok()) << to_string(result.status);
  if (!result.ok()) return {};
  return std::get<RosvBroadcast>(*result.message);
}

// The first tick whose frames (leaving at t_{k+1}) may start in a ROSV slot.
lockstep::TickIndex first_broadcast_tick(const Scenario& s) {
  const double air_s = air_time_s(s.comms.modem, static_cast<int>(kRosvBroadcastFrameBytes));
  for (lockstep::TickIndex k = 0;; ++k) {
    if (comms::may_transmit(s.comms, kRosvNode, (k + 1) * s.run.tick_s, air_s)) return k;
  }
}

class RosvAgentTest : public shoal::test::ShoalTest {};

// ---- the broadcast ------------------------------------------------------------------------

TEST_F(RosvAgentTest, BroadcastIsExactWithinCodecResolutionWithoutNoise) {
  const Scenario s = scenario(
      "sensors:\n  gps: {sigma_m: 0}\n  heading: {sigma_deg: 0}\n"
      "  usbl: {sigma_m: 0, sigma_per_range: 0}\n");
  const lockstep::TickIndex k = first_broadcast_tick(s);
  const double t_s = k * s.run.tick_s;
  // A ROSV a little off the track, turned 30° off it; the reference vehicle below and aft.
  const Eigen::Vector3d p_W_rosv(0.15 * t_s - 0.4, 0.7, 0.0);
  const double heading_rad = 30.0 * kPi / 180.0;
  const Eigen::Vector3d p_W_ref(p_W_rosv.x() - 1.5, p_W_rosv.y() + 2.5, 11.2);

  RosvAgent agent(s);
  const RosvOutputs out = agent.step(k, {exact_sensors(p_W_rosv, heading_rad, p_W_ref), {}, std::nullopt});
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(out.frames[0].payload.size(), kRosvBroadcastFrameBytes);
  EXPECT_EQ(out.frames[0].src, kRosvNodeId);
  EXPECT_EQ(out.frames[0].dst, comms::kBroadcast);
  const RosvBroadcast b = decode_broadcast(out.frames[0]);

  // eq. 14: G_d sits depth_offset_m below the ROSV, moving at the track velocity.
  const Eigen::Vector3d G_d_truth = p_W_rosv + Eigen::Vector3d(0, 0, s.rosv.depth_offset_m);
  EXPECT_LE((b.p_W_Gd - G_d_truth).cwiseAbs().maxCoeff(), kPositionResolution_m);
  EXPECT_LE((b.v_W_Gd - Eigen::Vector3d(0.15, 0, 0)).cwiseAbs().maxCoeff(),
            kVelocityResolution_mps);
  EXPECT_NEAR(b.t_s, t_s, kTimeResolution_s);
  // eq. 13: the reference vehicle's one world position, with the fix's time.
  EXPECT_LE((b.p_W_ref - p_W_ref).cwiseAbs().maxCoeff(), kPositionResolution_m);
  EXPECT_NEAR(b.t_fix_s, t_s, kTimeResolution_s);
  EXPECT_EQ(b.seq, 0);
}

TEST_F(RosvAgentTest, BroadcastMatchesTruthWithinGpsHeadingAndUsblNoise) {
  const Scenario s = scenario(
      "seed: 7\n"
      "sensors:\n  gps: {sigma_m: 0.3}\n  heading: {sigma_deg: 0.5}\n"
      "  usbl: {sigma_m: 0.05, sigma_per_range: 0.004}\n");
  const double sigma_gps = s.sensors.gps.sigma_m;
  const double sigma_heading = s.sensors.heading.sigma_deg * kPi / 180.0;
  const lockstep::TickIndex k = first_broadcast_tick(s);
  const double t_s = k * s.run.tick_s;
  Gaussian gauss(s.seed);

  // Errors normalised by the σ the noise model predicts for each sample and axis: they must
  // be standard normal. G_d: horizontal GPS noise only, z exact. p_W_ref: GPS + heading error
  // × lever arm (δψ·(−d_E, d_N) to first order) + USBL, whose σ grows with slant range.
  constexpr int kSamples = 2000;
  std::vector<double> z_G_d, z_ref;
  double max_G_d_depth_error_m = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector3d p_W_rosv(gauss.uniform(0, 80), gauss.uniform(-5, 5), 0.0);
    const double heading_rad = gauss.uniform(-kPi, kPi);
    const Eigen::Vector3d d_W(gauss.uniform(-20, 20), gauss.uniform(-20, 20), gauss.uniform(5, 15));
    const Eigen::Vector3d p_W_ref = p_W_rosv + d_W;
    const double sigma_usbl = s.sensors.usbl.sigma_m + s.sensors.usbl.sigma_per_range * d_W.norm();

    RosvSensorFrame sensors = exact_sensors(p_W_rosv, heading_rad, p_W_ref);
    sensors.p_W_gps += Eigen::Vector3d(sigma_gps * gauss(), sigma_gps * gauss(), 0.0);
    sensors.heading_rad += sigma_heading * gauss();
    sensors.p_R_ref += sigma_usbl * Eigen::Vector3d(gauss(), gauss(), gauss());

    RosvAgent agent(s);
    const RosvOutputs out = agent.step(k, {sensors, {}, std::nullopt});
    ASSERT_EQ(out.frames.size(), 1u);
    const RosvBroadcast b = decode_broadcast(out.frames[0]);
    ASSERT_NEAR(b.t_s, t_s, kTimeResolution_s);
    ASSERT_NEAR(b.t_fix_s, t_s, kTimeResolution_s);

    const Eigen::Vector3d e_G_d =
        b.p_W_Gd - (p_W_rosv + Eigen::Vector3d(0, 0, s.rosv.depth_offset_m));
    z_G_d.push_back(e_G_d.x() / sigma_gps);
    z_G_d.push_back(e_G_d.y() / sigma_gps);
    max_G_d_depth_error_m = std::max(max_G_d_depth_error_m, std::abs(e_G_d.z()));

    const Eigen::Vector3d e_ref = b.p_W_ref - p_W_ref;
    const double sigma_x = std::hypot(sigma_gps, sigma_heading * d_W.y(), sigma_usbl);
    const double sigma_y = std::hypot(sigma_gps, sigma_heading * d_W.x(), sigma_usbl);
    z_ref.push_back(e_ref.x() / sigma_x);
    z_ref.push_back(e_ref.y() / sigma_y);
    z_ref.push_back(e_ref.z() / sigma_usbl);
  }

  EXPECT_LE(max_G_d_depth_error_m, kPositionResolution_m);
  for (const auto* z : {&z_G_d, &z_ref}) {
    double sum = 0.0, sum_sq = 0.0, max_abs = 0.0;
    for (double v : *z) {
      sum += v;
      sum_sq += v * v;
      max_abs = std::max(max_abs, std::abs(v));
    }
    const double n = static_cast<double>(z->size());
    const double mean = sum / n;
    const double std_dev = std::sqrt(sum_sq / n - mean * mean);
    // Within the noise: no error beyond 4.5σ (P ≈ 7e-6 each), unbiased (4 standard errors),
    // and as large as the noise predicts (±10% is > 6 standard errors of the spread), so the
    // agent neither adds error nor hides it.
    EXPECT_LT(max_abs, 4.5);
    EXPECT_NEAR(mean, 0.0, 4.0 / std::sqrt(n));
    EXPECT_NEAR(std_dev, 1.0, 0.1);
  }
}

TEST_F(RosvAgentTest, BeforeTheFirstGpsFixTheInitialPoseStands) {
  // An east-going track: the initial heading is 90°, G_d(0) under the first waypoint.
  const Scenario s = scenario(
      "track:\n  waypoints_m: [[5, -3], [5, 77]]\n"
      "obstacles: []\n" +
      kLongRosvSlot);
  RosvAgent agent(s);
  RosvSensorFrame sensors;
  sensors.usbl_fresh = true;
  sensors.p_R_ref = Eigen::Vector3d(1.0, 0.0, 9.0);  // 1 m ahead, i.e. 1 m east
  const RosvOutputs out = agent.step(0, {sensors, {}, std::nullopt});
  ASSERT_EQ(out.frames.size(), 1u);
  const RosvBroadcast b = decode_broadcast(out.frames[0]);
  EXPECT_LE((b.p_W_Gd - Eigen::Vector3d(5, -3, s.rosv.depth_offset_m)).cwiseAbs().maxCoeff(),
            kPositionResolution_m);
  EXPECT_NEAR(b.t_s, 0.0, kTimeResolution_s);
  EXPECT_LE((b.v_W_Gd - Eigen::Vector3d(0, 0.15, 0)).cwiseAbs().maxCoeff(),
            kVelocityResolution_mps);
  EXPECT_LE((b.p_W_ref - Eigen::Vector3d(5, -2, 9)).cwiseAbs().maxCoeff(), kPositionResolution_m);
}

TEST_F(RosvAgentTest, NoBroadcastBeforeTheFirstUsblFix) {
  const Scenario s = scenario(kLongRosvSlot);
  RosvAgent agent(s);
  RosvSensorFrame sensors;
  sensors.gps_fresh = true;  // GPS but no USBL: no p_W_ref to send
  for (lockstep::TickIndex k = 0; k < 400; ++k) {
    sensors.p_W_gps = Eigen::Vector3d(0.15 * k * s.run.tick_s, 0, 0);
    sensors.usbl_fresh = k == 360;  // in the second cycle's slot, which starts at 7 s
    sensors.p_R_ref = Eigen::Vector3d(0, 0, 10);
    const RosvOutputs out = agent.step(k, {sensors, {}, std::nullopt});
    EXPECT_EQ(out.frames.size(), k == 360 ? 1u : 0u) << k;
  }
}

TEST_F(RosvAgentTest, AUsblFixBetweenGpsFixesUsesTheDeadReckonedPose) {
  // GPS at t = 0 only, the USBL fix at tick 37: the ROSV has moved on by its own commands
  // (physics moves it by them), and eq. 13 takes its pose at the fix's time. G_d keeps the
  // GPS fix's position and time; receivers extrapolate it with its velocity.
  const Scenario s = scenario(kLongRosvSlot);
  RosvAgent agent(s);
  Eigen::Vector3d p_W_rosv(0.2, -0.3, 0);
  const Eigen::Vector3d d_W(-4, 3, 12);  // reference vehicle from the ROSV
  for (lockstep::TickIndex k = 0; k <= 37; ++k) {
    RosvSensorFrame sensors = exact_sensors(p_W_rosv, 0.0, p_W_rosv + d_W);
    sensors.gps_fresh = sensors.heading_fresh = k == 0;
    sensors.usbl_fresh = k == 37;
    const RosvOutputs out = agent.step(k, {sensors, {}, std::nullopt});
    if (k == 37) {
      ASSERT_EQ(out.frames.size(), 1u);
      const RosvBroadcast b = decode_broadcast(out.frames[0]);
      EXPECT_LE((b.p_W_ref - (p_W_rosv + d_W)).cwiseAbs().maxCoeff(), kPositionResolution_m);
      EXPECT_NEAR(b.t_fix_s, 37 * s.run.tick_s, kTimeResolution_s);
      EXPECT_LE(
          (b.p_W_Gd - Eigen::Vector3d(0.2, -0.3, s.rosv.depth_offset_m)).cwiseAbs().maxCoeff(),
          kPositionResolution_m);
      EXPECT_NEAR(b.t_s, 0.0, kTimeResolution_s);
    } else {
      EXPECT_TRUE(out.frames.empty()) << k;
    }
    p_W_rosv += out.v_W_cmd * s.run.tick_s;
  }
}

// ---- the TDMA slot ------------------------------------------------------------------------

// Steps an agent over [0, duration) with exact, fresh sensors of a ROSV that moves as
// physics moves it (by its own command) and a reference vehicle 10 m below it; returns the
// ticks that carried frames, checking each frame on the way.
std::vector<lockstep::TickIndex> broadcast_ticks(const Scenario& s, double duration_s) {
  RosvAgent agent(s);
  Eigen::Vector3d p_W_rosv(0, 0, 0);
  std::vector<lockstep::TickIndex> ticks;
  const auto last = static_cast<lockstep::TickIndex>(std::lround(duration_s / s.run.tick_s));
  for (lockstep::TickIndex k = 0; k < last; ++k) {
    const Eigen::Vector3d p_W_ref = p_W_rosv + Eigen::Vector3d(0, 0, 10);
    const RosvOutputs out = agent.step(k, {exact_sensors(p_W_rosv, 0.0, p_W_ref), {}, std::nullopt});
    EXPECT_LE(out.frames.size(), 1u);
    for (const comms::ModemFrame& frame : out.frames) {
      EXPECT_EQ(frame.seq, ticks.size());
      EXPECT_EQ(decode_broadcast(frame).seq, static_cast<std::uint8_t>(ticks.size()));
      EXPECT_LE(static_cast<int>(frame.payload.size()), s.comms.schedule.message_bytes);
      ticks.push_back(k);
    }
    p_W_rosv += out.v_W_cmd * s.run.tick_s;
  }
  return ticks;
}

// Every broadcast starts in a ROSV slot and is heard by everyone before the slot ends;
// at most one per slot.
void expect_inside_rosv_slots(const Scenario& s, const std::vector<lockstep::TickIndex>& ticks) {
  const double air_s = air_time_s(s.comms.modem, static_cast<int>(kRosvBroadcastFrameBytes));
  std::set<long> slots_used;
  for (lockstep::TickIndex k : ticks) {
    const double t_tx_s = (k + 1) * s.run.tick_s;  // AgentOutput{k} leaves at t_{k+1}
    const std::optional<TdmaSlot> slot = comms::slot_of(s.comms.schedule, kRosvNode, t_tx_s);
    ASSERT_TRUE(slot.has_value()) << "tick " << k;
    const double cycle_start_s =
        std::floor((t_tx_s + 1e-9) / s.comms.schedule.cycle_s) * s.comms.schedule.cycle_s;
    const double slot_end_s = cycle_start_s + slot->start_s + slot->length_s;
    EXPECT_LE(t_tx_s + air_s + s.comms.schedule.max_range_m / s.comms.sound_speed_mps +
                  s.comms.schedule.guard_s,
              slot_end_s + 1e-9)
        << "tick " << k;
    EXPECT_TRUE(slots_used.insert(std::lround((cycle_start_s + slot->start_s) * 1000)).second)
        << "a second broadcast in the slot of tick " << k;
  }
}

TEST_F(RosvAgentTest, BroadcastsOncePerSlotOfTheDerivedSchedule) {
  // whoi_psk_490, five 1 s slots, rosv first: 0.822 s air + 0.067 s + 0.1 s guard leaves
  // 11 ms of slack, so only a frame leaving at a slot's start fits — t = 0 is out of reach
  // (frames of tick 0 leave at 0.02 s), then every 5 s.
  const Scenario s = scenario("");
  const std::vector<lockstep::TickIndex> ticks = broadcast_ticks(s, 30.0);
  expect_inside_rosv_slots(s, ticks);
  EXPECT_EQ(ticks, (std::vector<lockstep::TickIndex>{249, 499, 749, 999, 1249, 1499}));
}

TEST_F(RosvAgentTest, BroadcastsOnceInALongSlot) {
  // A 3 s ROSV slot has room for about 100 starts; the ROSV still sends one broadcast.
  const Scenario s = scenario(kLongRosvSlot);
  const std::vector<lockstep::TickIndex> ticks =
      broadcast_ticks(s, 21.0);  // t_tx 0.02, 7, 14, 21 s
  expect_inside_rosv_slots(s, ticks);
  EXPECT_EQ(ticks, (std::vector<lockstep::TickIndex>{0, 349, 699, 1049}));
}

TEST_F(RosvAgentTest, SilentWhenNoSlotFitsTheBroadcast) {
  // nanomodem_640 (no frame padding): a 0.3 s slot fits a 6-byte message (0.075 s on air +
  // 0.067 s + 0.1 s guard) but never the 32-byte broadcast (0.4 s on air).
  const Scenario s = scenario(
      "comms:\n  profile: nanomodem_640\n  schedule:\n    message_bytes: 6\n    slots:\n"
      "      - {node: rosv, start_s: 0, length_s: 0.3}\n"
      "      - {node: v0, start_s: 0.3, length_s: 0.3}\n"
      "      - {node: v1, start_s: 0.6, length_s: 0.3}\n"
      "      - {node: v2, start_s: 0.9, length_s: 0.3}\n"
      "      - {node: v3, start_s: 1.2, length_s: 0.3}\n");
  EXPECT_TRUE(broadcast_ticks(s, 30.0).empty());
}

// ---- the velocity command -----------------------------------------------------------------

RosvOutputs step_with_gps(RosvAgent& agent, lockstep::TickIndex k, const Eigen::Vector3d& p_W_gps,
                          double heading_rad = 0.0) {
  RosvSensorFrame sensors;
  sensors.gps_fresh = sensors.heading_fresh = true;
  sensors.p_W_gps = p_W_gps;
  sensors.heading_rad = heading_rad;
  return agent.step(k, {sensors, {}, std::nullopt});
}

TEST_F(RosvAgentTest, OnTrackTheCommandIsTheTrackVelocity) {
  // Default track: north from (0, 0) at 0.15 m/s; the reference point at t is (0.15 t, 0).
  const Scenario s = scenario("");
  RosvAgent agent(s);
  for (lockstep::TickIndex k : {0u, 1u, 50u, 1000u, 10000u}) {
    const double t_s = k * s.run.tick_s;
    const RosvOutputs out = step_with_gps(agent, k, {0.15 * t_s, 0, 0});
    EXPECT_LE((out.v_W_cmd - Eigen::Vector3d(0.15, 0, 0)).norm(), 1e-12) << k;
    EXPECT_EQ(out.yaw_rate_cmd_rps, 0.0);
    EXPECT_FALSE(out.diag.speed_limited);
  }
}

TEST_F(RosvAgentTest, OffTrackThePTermPointsBack) {
  const Scenario s = scenario("");
  const double k_p = s.rosv.p_gain_per_s;
  const lockstep::TickIndex k = 500;  // t = 10 s, reference point (1.5, 0)
  const Eigen::Vector3d p_ref(1.5, 0, 0), v_track(0.15, 0, 0);
  for (const Eigen::Vector3d& offset : {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -0.4, 0),
                                        Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(0.6, 0.3, 0)}) {
    RosvAgent agent(s);
    const RosvOutputs out = step_with_gps(agent, k, p_ref + offset);
    const Eigen::Vector3d correction = out.v_W_cmd - v_track;
    EXPECT_LE((correction + k_p * offset).norm(), 1e-12) << offset.transpose();
    EXPECT_LT(correction.dot(offset), 0.0);
    EXPECT_EQ(out.v_W_cmd.z(), 0.0);
  }
}

TEST_F(RosvAgentTest, TheCommandIsLimitedToMaxSpeedKeepingItsDirection) {
  const Scenario s = scenario("");
  RosvAgent agent(s);
  const Eigen::Vector3d offset(0, 10, 0);  // 10 m east of (1.5, 0): 0.15 N, −5 E unlimited
  const RosvOutputs out = step_with_gps(agent, 500, Eigen::Vector3d(1.5, 0, 0) + offset);
  EXPECT_TRUE(out.diag.speed_limited);
  EXPECT_NEAR(out.v_W_cmd.norm(), s.rosv.max_speed_mps, 1e-12);
  const Eigen::Vector3d unlimited(0.15, -s.rosv.p_gain_per_s * 10, 0);
  EXPECT_NEAR(out.v_W_cmd.normalized().dot(unlimited.normalized()), 1.0, 1e-12);
}

TEST_F(RosvAgentTest, FollowsEveryLegAndStopsAtTheEnd) {
  // (0,0) → (10,0) → (10,10) at 0.5 m/s: the corner at 20 s, the end at 40 s.
  const Scenario s = scenario(
      "track:\n  waypoints_m: [[0, 0], [10, 0], [10, 10]]\n  speed_mps: 0.5\n"
      "obstacles: []\n");
  RosvAgent agent(s);
  struct Case {
    double t_s;
    Eigen::Vector3d p_ref, v_track;
    double leg_heading_rad;
  };
  for (const Case& c :
       {Case{10.0, {5, 0, 0}, {0.5, 0, 0}, 0.0}, Case{30.0, {10, 5, 0}, {0, 0.5, 0}, kPi / 2},
        Case{50.0, {10, 10, 0}, {0, 0, 0}, kPi / 2}}) {
    const auto k = static_cast<lockstep::TickIndex>(std::lround(c.t_s / s.run.tick_s));
    const RosvOutputs out = step_with_gps(agent, k, c.p_ref, c.leg_heading_rad);
    EXPECT_LE((out.v_W_cmd - c.v_track).norm(), 1e-12) << c.t_s;
    EXPECT_NEAR(out.yaw_rate_cmd_rps, 0.0, 1e-12) << c.t_s;
  }
}

TEST_F(RosvAgentTest, ClosedLoopReturnsToTheTrackBetweenSparseGpsFixes) {
  // A kinematic ROSV starting 3 m west of the track and 1 m behind, a GPS fix once a second:
  // between fixes the agent dead-reckons with its own commands, so it neither saw-tooths nor
  // drifts; the error decays like exp(−k_p t).
  const Scenario s = scenario("");
  RosvAgent agent(s);
  Eigen::Vector3d p_W_rosv(-1, -3, 0);
  double max_estimate_error_m = 0.0;
  RosvOutputs out;
  for (lockstep::TickIndex k = 0; k <= 2000; ++k) {
    RosvSensorFrame sensors;
    sensors.gps_fresh = k % 50 == 0;
    sensors.p_W_gps = p_W_rosv;
    out = agent.step(k, {sensors, {}, std::nullopt});
    max_estimate_error_m =
        std::max(max_estimate_error_m, (out.diag.p_W_rosv_est - p_W_rosv).norm());
    p_W_rosv += out.v_W_cmd * s.run.tick_s;
  }
  const double t_s = 2000 * s.run.tick_s;  // 40 s: e^{−20} of the initial error
  EXPECT_LE(max_estimate_error_m, 1e-9);
  EXPECT_LE((p_W_rosv - Eigen::Vector3d(0.15 * (t_s + s.run.tick_s), 0, 0)).norm(), 1e-6);
  EXPECT_LE((out.v_W_cmd - Eigen::Vector3d(0.15, 0, 0)).norm(), 1e-6);
}

TEST_F(RosvAgentTest, YawRateTurnsTheShortWayTowardsTheLeg) {
  // A west-going track: the leg's heading is π; a heading of −π + 0.05 is 0.05 rad past it.
  const Scenario s = scenario("track:\n  waypoints_m: [[0, 0], [-80, 0]]\nobstacles: []\n");
  const double k_p = s.rosv.p_gain_per_s;
  {
    RosvAgent agent(s);
    EXPECT_NEAR(step_with_gps(agent, 0, {0, 0, 0}, -kPi + 0.05).yaw_rate_cmd_rps, -k_p * 0.05,
                1e-12);
  }
  {
    RosvAgent agent(s);
    EXPECT_NEAR(step_with_gps(agent, 0, {0, 0, 0}, kPi - 0.1).yaw_rate_cmd_rps, k_p * 0.1, 1e-12);
  }
  {
    RosvAgent agent(s);  // a big error is limited
    EXPECT_DOUBLE_EQ(step_with_gps(agent, 0, {0, 0, 0}, kPi / 2).yaw_rate_cmd_rps, kMaxYawRate_rps);
  }
}

// ---- bad input and bookkeeping ------------------------------------------------------------

TEST_F(RosvAgentTest, NonFiniteSensorValuesAreRefusedAsDropouts) {
  const Scenario s = scenario(kLongRosvSlot);
  RosvAgent agent(s);
  const Eigen::Vector3d p_W_ref(0, 0, 10);
  RosvOutputs out = agent.step(0, {exact_sensors({0, 0, 0}, 0.0, p_W_ref), {}, std::nullopt});
  const Eigen::Vector3d v_W_0 = out.v_W_cmd;

  // Tick 1: every value flagged fresh but not finite.
  RosvSensorFrame bad;
  bad.gps_fresh = bad.heading_fresh = bad.usbl_fresh = true;
  bad.p_W_gps = Eigen::Vector3d(kNaN, 0, 0);
  bad.heading_rad = std::numeric_limits<double>::infinity();
  bad.p_R_ref = Eigen::Vector3d(0, kNaN, 0);
  out = agent.step(1, {bad, {}, std::nullopt});
  EXPECT_EQ(out.diag.counters.gps_rejected, 1u);
  EXPECT_EQ(out.diag.counters.heading_rejected, 1u);
  EXPECT_EQ(out.diag.counters.usbl_rejected, 1u);
  // The estimates dead-reckoned on from tick 0; nothing non-finite reaches the outputs.
  EXPECT_LE((out.diag.p_W_rosv_est - v_W_0 * s.run.tick_s).norm(), 1e-12);
  EXPECT_NEAR(out.diag.p_W_rosv_age_s, s.run.tick_s, 1e-12);
  EXPECT_TRUE(out.v_W_cmd.allFinite());
  EXPECT_TRUE(std::isfinite(out.yaw_rate_cmd_rps));
  EXPECT_TRUE(std::isfinite(out.diag.heading_est_rad));
  ASSERT_TRUE(out.diag.p_W_ref_est.has_value());
  EXPECT_EQ(*out.diag.p_W_ref_est, p_W_ref);
  EXPECT_EQ(out.diag.t_fix_s, 0.0);

  // Values not flagged fresh are never read, whatever they hold.
  bad.gps_fresh = bad.heading_fresh = bad.usbl_fresh = false;
  out = agent.step(2, {bad, {}, std::nullopt});
  EXPECT_EQ(out.diag.counters.gps_rejected, 1u);
  EXPECT_EQ(out.diag.counters.usbl_rejected, 1u);
  EXPECT_TRUE(out.v_W_cmd.allFinite());
}

// The USBL tracks the reference vehicle only: a fix that says it is of another one is refused as
// a dropout (the estimate stays), in every transport alike, since the core decides.
TEST_F(RosvAgentTest, AUsblFixOfAnotherVehicleIsRefused) {
  const Scenario s = scenario(kLongRosvSlot);
  const auto reference = static_cast<lockstep::ProducerId>(s.vehicles.reference + 1);
  const auto other = static_cast<lockstep::ProducerId>(reference == 1 ? 2 : 1);
  RosvAgent agent(s);
  const Eigen::Vector3d p_W_ref(0, 0, 10);
  RosvOutputs out = agent.step(0, {exact_sensors({0, 0, 0}, 0.0, p_W_ref), {}, reference});
  ASSERT_TRUE(out.diag.p_W_ref_est.has_value());
  EXPECT_EQ(*out.diag.p_W_ref_est, p_W_ref);

  out = agent.step(1, {exact_sensors({0, 0, 0}, 0.0, Eigen::Vector3d(7, 7, 10)), {}, other});
  EXPECT_EQ(*out.diag.p_W_ref_est, p_W_ref);
  EXPECT_EQ(out.diag.t_fix_s, 0.0);

  // Unset: the reference's (the transports always say; tests that build inputs by hand need not).
  out = agent.step(2, {exact_sensors({0, 0, 0}, 0.0, Eigen::Vector3d(1, 2, 10)), {}, std::nullopt});
  EXPECT_LE((*out.diag.p_W_ref_est - Eigen::Vector3d(1, 2, 10)).norm(), 1e-12);
}

TEST_F(RosvAgentTest, ABroadcastTheCodecRefusesIsNotSent) {
  // A (bad but finite) GPS fix 3 km from the origin: beyond the codec's ±2000 m.
  const Scenario s = scenario(kLongRosvSlot);
  RosvAgent agent(s);
  RosvSensorFrame sensors = exact_sensors({3000, 0, 0}, 0.0, {3000, 0, 10});
  RosvOutputs out = agent.step(0, {sensors, {}, std::nullopt});
  EXPECT_TRUE(out.frames.empty());
  EXPECT_EQ(out.diag.counters.broadcasts_refused, 1u);
  EXPECT_EQ(out.diag.counters.broadcasts_sent, 0u);
  EXPECT_TRUE(out.v_W_cmd.allFinite());
  EXPECT_NEAR(out.v_W_cmd.norm(), s.rosv.max_speed_mps, 1e-12);  // heading back, limited
  // Not retried within the slot; the next slot carries a good fix.
  out = agent.step(1, {exact_sensors({0, 0, 0}, 0.0, {0, 0, 10}), {}, std::nullopt});
  EXPECT_TRUE(out.frames.empty());
  out = agent.step(349, {exact_sensors({52.35, 0, 0}, 0.0, {52.35, 0, 10}), {}, std::nullopt});
  ASSERT_EQ(out.frames.size(), 1u);
  EXPECT_EQ(decode_broadcast(out.frames[0]).seq, 0);
  EXPECT_EQ(out.diag.counters.broadcasts_sent, 1u);
}

TEST_F(RosvAgentTest, TicksMustAdvance) {
  const Scenario s = scenario("");
  RosvAgent agent(s);
  agent.step(3, {});
  EXPECT_THROW(agent.step(3, {}), std::logic_error);
  EXPECT_THROW(agent.step(2, {}), std::logic_error);
  EXPECT_NO_THROW(agent.step(5, {}));
}

TEST_F(RosvAgentTest, DeliveriesAreCountedAndMalformedOnesRejected) {
  const Scenario s = scenario("");
  RosvAgent agent(s);
  comms::Delivery good;
  good.frame.src = 1;
  good.frame.payload =
      encode(VehicleState{.sender_id = 1, .p_obj_V = {1, 2, 0}, .seq = 4, .t_s = 0}, CodecConfig{});
  comms::Delivery corrupt = good;
  corrupt.frame.payload[3] ^= 0x10;
  RosvOutputs out = agent.step(0, {{}, {good, corrupt}, std::nullopt});
  EXPECT_EQ(out.diag.counters.deliveries_received, 2u);
  EXPECT_EQ(out.diag.counters.frames_rejected, 1u);
  out = agent.step(1, {{}, {good}, std::nullopt});
  EXPECT_EQ(out.diag.counters.deliveries_received, 3u);
  EXPECT_EQ(out.diag.counters.frames_rejected, 1u);
}

}  // namespace
}  // namespace shoal::rosv
