// The distance estimator (eqs. 10–16, Table 1, as DESIGN.md's geometry) against truth built
// here independently: bodies are placed in W with Eigen transforms (a vehicle, its arm by a
// DH chain written out again below, the object through the grasp and connection point, the
// peers from the object), and every expected distance is read off those placements. With
// aged inputs (late broadcasts, a fix that arrives seconds after its time, a noisy DVL) the
// error stays inside the bound each test states.
#include "shoal/vehicle/localisation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "test_support.hpp"

namespace shoal::vehicle {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr std::uint64_t kSeed = 20161004;
// [m] the age-0 acceptance of issue 4
constexpr double kExact_m = 1e-9;

class LocalisationTest : public shoal::test::ShoalTest {
 protected:
  std::mt19937_64 rng_{kSeed};

  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }

  Matrix3d random_rotation() {
    std::normal_distribution<double> normal;
    return Eigen::Quaterniond(normal(rng_), normal(rng_), normal(rng_), normal(rng_))
        .normalized()
        .toRotationMatrix();
  }

  Isometry3d random_pose(double extent_m) {
    Isometry3d X = Isometry3d::Identity();
    X.linear() = random_rotation();
    X.translation() = Vector3d(uniform(-extent_m, extent_m), uniform(-extent_m, extent_m),
                               uniform(-extent_m, extent_m));
    return X;
  }

  PoseConfig random_pose_config(double extent_m) {
    return PoseConfig{Vector3d(uniform(-extent_m, extent_m), uniform(-extent_m, extent_m),
                               uniform(-extent_m, extent_m)),
                      Vector3d(uniform(-180, 180), uniform(-80, 80), uniform(-180, 180))};
  }

  Vector7d random_posture() {
    Vector7d q;
    for (int i = 0; i < 7; ++i) q(i) = uniform(-150.0, 150.0) * kDeg;
    return q;
  }
};

// Standard DH written out independently of the library: each factor of
// Rz(q + offset)·Tz(d)·Tx(a)·Rx(α) as its own Eigen object, composed in that order.
Isometry3d dh_chain(const std::vector<DhRow>& dh, const Vector7d& q) {
  Isometry3d X = Isometry3d::Identity();
  for (std::size_t i = 0; i < dh.size(); ++i) {
    X = X * Eigen::AngleAxisd(q(static_cast<int>(i)) + dh[i].theta_offset_deg * kDeg,
                              Vector3d::UnitZ());
    X = X * Eigen::Translation3d(0.0, 0.0, dh[i].d_m);
    X = X * Eigen::Translation3d(dh[i].a_m, 0.0, 0.0);
    X = X * Eigen::AngleAxisd(dh[i].alpha_deg * kDeg, Vector3d::UnitX());
  }
  return X;
}

// A pose from roll, pitch, yaw [deg] composed as three separate rotations (not to_isometry).
Isometry3d pose(const PoseConfig& p) {
  Isometry3d X = Isometry3d::Identity();
  X.translate(p.position_m);
  X.rotate(Eigen::AngleAxisd(p.rpy_deg.z() * kDeg, Vector3d::UnitZ()));
  X.rotate(Eigen::AngleAxisd(p.rpy_deg.y() * kDeg, Vector3d::UnitY()));
  X.rotate(Eigen::AngleAxisd(p.rpy_deg.x() * kDeg, Vector3d::UnitX()));
  return X;
}

// The bodies of one instant, placed in W.
struct Placement {
  Isometry3d X_W_obj;
  std::vector<Isometry3d> X_W_V;   // one per vehicle
  std::vector<Isometry3d> X_W_EE;  // one per vehicle
};

// Vehicle `anchor` at X_W_Va with posture q[anchor]; its end-effector by the DH chain; the
// object hangs on that end-effector through the grasp and the connection point; every other
// vehicle hangs on its own connection point with its own posture.
Placement place_from_vehicle(const Scenario& s, int anchor, const Isometry3d& X_W_Va,
                             const std::vector<Vector7d>& q) {
  const Isometry3d X_V_B = pose(s.vehicles.arm.mount);
  const Isometry3d X_CP_EE = pose(s.object.grasp);
  Placement out;
  const Isometry3d X_W_EEa = X_W_Va * X_V_B * dh_chain(s.vehicles.arm.dh, q[anchor]);
  out.X_W_obj = X_W_EEa * X_CP_EE.inverse() *
                pose(s.object.connection_points[static_cast<std::size_t>(anchor)]).inverse();
  for (int j = 0; j < s.vehicles.count; ++j) {
    const Isometry3d X_W_EE = out.X_W_obj * pose(s.object.connection_points[j]) * X_CP_EE;
    out.X_W_EE.push_back(X_W_EE);
    out.X_W_V.push_back(j == anchor ? X_W_Va
                                    : X_W_EE * dh_chain(s.vehicles.arm.dh, q[j]).inverse() *
                                          X_V_B.inverse());
  }
  return out;
}

// Every vehicle hangs on its connection point of an object placed at X_W_obj.
Placement place_from_object(const Scenario& s, const Isometry3d& X_W_obj,
                            const std::vector<Vector7d>& q) {
  const Isometry3d X_V_B = pose(s.vehicles.arm.mount);
  const Isometry3d X_CP_EE = pose(s.object.grasp);
  Placement out{X_W_obj, {}, {}};
  for (int j = 0; j < s.vehicles.count; ++j) {
    const Isometry3d X_W_EE = X_W_obj * pose(s.object.connection_points[j]) * X_CP_EE;
    out.X_W_EE.push_back(X_W_EE);
    out.X_W_V.push_back(X_W_EE * dh_chain(s.vehicles.arm.dh, q[j]).inverse() * X_V_B.inverse());
  }
  return out;
}

// A swarm of four with a non-trivial grasp, mount and connection points.
Scenario skewed_scenario() {
  Scenario s;
  s.vehicles.count = 4;
  s.vehicles.arm.mount = PoseConfig{Vector3d(0.4, 0.05, 0.2), Vector3d(4.0, -3.0, 20.0)};
  s.object.grasp = PoseConfig{Vector3d(0.0, 0.0, -0.05), Vector3d(180.0, 10.0, -30.0)};
  s.object.connection_points = default_connection_points(s.object.size_m, s.vehicles.count);
  s.object.connection_points[1].rpy_deg = Vector3d(0.0, 0.0, 90.0);
  s.object.connection_points[2].rpy_deg = Vector3d(5.0, -5.0, 180.0);
  return s;
}

void expect_near(const Vector3d& estimate, const Vector3d& truth, double tolerance,
                 const char* what) {
  EXPECT_LE((estimate - truth).norm(), tolerance)
      << what << ": estimate " << estimate.transpose() << ", truth " << truth.transpose();
}

// ---- age 0: every distance of Table 1 equals the truth ------------------------------------

TEST_F(LocalisationTest, AgeZeroConsistentInputsGiveTheTruthWithin1e9) {
  constexpr int kTrials = 200;
  for (int trial = 0; trial < kTrials; ++trial) {
    Scenario s = skewed_scenario();
    for (PoseConfig& cp : s.object.connection_points) cp = random_pose_config(2.0);
    s.object.grasp = random_pose_config(0.2);
    s.vehicles.arm.mount = random_pose_config(0.5);
    const int self = trial % 4;
    s.vehicles.reference = (trial / 4) % 4;
    std::vector<Vector7d> q;
    for (int j = 0; j < 4; ++j) q.push_back(random_posture());
    const Placement world = place_from_vehicle(s, self, random_pose(50.0), q);

    const double t_s = uniform(0.0, 1000.0);
    const Vector3d p_W_Gd(uniform(-100, 100), uniform(-100, 100), uniform(0, 50));
    const Vector3d v_W_Gd(uniform(-1, 1), uniform(-1, 1), uniform(-0.1, 0.1));
    std::vector<Vector3d> p_W_obs{Vector3d(uniform(-60, 60), uniform(-60, 60), uniform(-60, 60)),
                                  Vector3d(uniform(-60, 60), uniform(-60, 60), uniform(-60, 60))};

    // What the vehicle's sensors and the acoustic channel hand it.
    DistanceEstimator estimator(s, self);
    for (int j = 0; j < 4; ++j) {
      if (j == self) continue;
      estimator.receive(
          j, VehicleState{static_cast<std::uint16_t>(j + 1),
                          world.X_W_obj.inverse() * world.X_W_V[j].translation(), 0, t_s});
    }
    estimator.receive(RosvBroadcast{p_W_Gd, v_W_Gd, t_s,
                                    world.X_W_V[s.vehicles.reference].translation(), t_s, 0});
    std::vector<Vector3d> p_V_obs;
    for (const Vector3d& p : p_W_obs) p_V_obs.push_back(world.X_W_V[self].inverse() * p);
    OwnSensors sensors;
    sensors.t_s = sensors.imu_t_s = sensors.dvl_t_s = sensors.joints_t_s = sensors.obstacle_t_s =
        t_s;
    sensors.R_W_V = world.X_W_V[self].linear();
    sensors.q = q[self];
    sensors.p_V_obs = p_V_obs;
    const LocalisationEstimate e = estimator.update(sensors);

    // eq. 10 and the object's attitude.
    const Isometry3d X_obj_V_true = world.X_W_obj.inverse() * world.X_W_V[self];
    expect_near(e.X_obj_V.value.translation(), X_obj_V_true.translation(), kExact_m, "p_obj_V");
    EXPECT_LE((e.R_W_obj.value - world.X_W_obj.linear()).norm(), 1e-12);
    EXPECT_EQ(e.R_W_obj.age_s, 0.0);

    // Own world position from the reference's fix (eq. 13).
    const Vector3d p_W_Vi = world.X_W_V[self].translation();
    EXPECT_EQ(e.p_W_V_source, EstimateSource::kMessage);
    expect_near(e.p_W_V.value, p_W_Vi, kExact_m, "p_W_V");
    EXPECT_EQ(e.p_W_V.age_s, 0.0);

    // Peers: d_ij (eqs. 11–12) and their world positions (eq. 13).
    ASSERT_EQ(e.peers.size(), 3u);
    for (const PeerEstimate& peer : e.peers) {
      const Vector3d p_W_Vj = world.X_W_V[peer.index].translation();
      EXPECT_EQ(peer.source, EstimateSource::kMessage);
      expect_near(peer.d_W.value, p_W_Vi - p_W_Vj, kExact_m, "d_ij");
      expect_near(peer.p_W_V.value, p_W_Vj, kExact_m, "p_W_Vj");
      EXPECT_EQ(peer.d_W.age_s, 0.0);
      EXPECT_EQ(peer.p_W_V.age_s, 0.0);
    }

    // G_d (eq. 14) at its broadcast time.
    expect_near(e.p_W_Gd.value, p_W_Gd, kExact_m, "G_d");
    EXPECT_EQ(e.p_W_Gd.age_s, 0.0);

    // eq. 15: arm base minus end-effector, read off the placement.
    const Vector3d p_W_B = world.X_W_V[self] * pose(s.vehicles.arm.mount).translation();
    expect_near(e.d_B_EE_W.value, p_W_B - world.X_W_EE[self].translation(), kExact_m, "p_B − p_EE");

    // eq. 16: vehicle minus obstacle point.
    ASSERT_EQ(e.d_obs_W.size(), p_W_obs.size());
    for (std::size_t k = 0; k < p_W_obs.size(); ++k) {
      expect_near(e.d_obs_W[k].value, p_W_Vi - p_W_obs[k], kExact_m, "p_W_V − p_W_obs");
      EXPECT_EQ(e.d_obs_W[k].age_s, 0.0);
    }
    if (HasFailure()) {
      ADD_FAILURE() << "trial " << trial << ", self " << self << ", reference "
                    << s.vehicles.reference;
      return;
    }
  }
}

// ---- before any message: the scenario's initial values ------------------------------------

// A scenario loaded from YAML, as a run would: the loader fills in the four corners.
TEST_F(LocalisationTest, BeforeAnyBroadcastTheScenarioGivesAgeZeroEstimates) {
  const Scenario s = load_scenario_from_string(
      "track:\n"
      "  waypoints_m: [[3, -4], [33, 36]]\n"
      "  speed_mps: 0.2\n"
      "object:\n"
      "  initial_position_m: [3, -4, 11]\n"
      "  grasp: {position_m: [0, 0, -0.05], rpy_deg: [180, 0, 30]}\n"
      "obstacles:\n"
      "  - {center_m: [30, 40, 11], diameter_m: 2}\n"
      "vehicles:\n"
      "  arm:\n"
      "    mount: {position_m: [0.4, 0, 0.2], rpy_deg: [0, 0, 15]}\n",
      "localisation.yaml");
  ASSERT_EQ(s.object.connection_points.size(), 4u);
  const int self = 2;
  // One posture for the whole swarm (the homogeneous start the estimator assumes).
  const Vector7d q = random_posture();
  const std::vector<Vector7d> postures(4, q);

  // The object where the scenario puts it: level, x_obj along the first leg (north 30, east 40).
  Isometry3d X_W_obj = Isometry3d::Identity();
  X_W_obj.translation() = s.object.initial_position_m;
  X_W_obj.linear() << 0.6, -0.8, 0.0,  //
      0.8, 0.6, 0.0,                   //
      0.0, 0.0, 1.0;
  const Placement world = place_from_object(s, X_W_obj, postures);

  DistanceEstimator estimator(s, self);
  OwnSensors sensors;
  sensors.R_W_V = world.X_W_V[self].linear();
  sensors.q = q;
  LocalisationEstimate e = estimator.update(sensors);

  EXPECT_EQ(e.p_W_V_source, EstimateSource::kScenario);
  expect_near(e.p_W_V.value, world.X_W_V[self].translation(), kExact_m, "p_W_V(0)");
  EXPECT_EQ(e.p_W_V.age_s, 0.0);
  for (const PeerEstimate& peer : e.peers) {
    EXPECT_EQ(peer.source, EstimateSource::kScenario);
    expect_near(peer.p_W_V.value, world.X_W_V[peer.index].translation(), kExact_m, "p_W_Vj(0)");
    EXPECT_EQ(peer.p_W_V.age_s, 0.0);
  }
  // G_d(0): 10 m (rosv.depth_offset_m) below the ROSV at the first waypoint.
  EXPECT_EQ(e.G_d_source, EstimateSource::kScenario);
  expect_near(e.p_W_Gd.value, Vector3d(3.0, -4.0, 10.0), kExact_m, "G_d(0)");
  EXPECT_EQ(e.p_W_Gd.age_s, 0.0);

  // 5 s later, still without a broadcast: G_d has moved 1 m along the leg, and says it is 5 s old.
  sensors.t_s = 5.0;
  e = estimator.update(sensors);
  expect_near(e.p_W_Gd.value, Vector3d(3.6, -3.2, 10.0), kExact_m, "G_d(5 s)");
  EXPECT_DOUBLE_EQ(e.p_W_Gd.age_s, 5.0);
  EXPECT_DOUBLE_EQ(e.p_W_V.age_s, 5.0);
  EXPECT_DOUBLE_EQ(e.peers.front().p_obj_V.age_s, 5.0);
}

// ---- aged inputs: bounded errors, known ages ----------------------------------------------

// G_d accelerates; the ROSV broadcasts every 4 s and each broadcast arrives 3 s late (one old
// one arrives out of order). Linear extrapolation from a broadcast of age a is off by exactly
// ½|a_Gd|·a² (≤ |Δv|·a, the velocity change over the age times the age); holding the stale
// value instead would be off by about |v|·a.
TEST_F(LocalisationTest, GdExtrapolationErrorUnderAccelerationStaysWithinHalfATimesAgeSquared) {
  const Scenario s = skewed_scenario();
  const Vector3d G0(10.0, -5.0, 10.0), v0(0.15, 0.02, 0.0), a(0.004, -0.003, 0.0005);
  auto G = [&](double t) -> Vector3d { return G0 + v0 * t + 0.5 * a * t * t; };
  auto v = [&](double t) -> Vector3d { return v0 + a * t; };

  DistanceEstimator estimator(s, 1);
  OwnSensors sensors;
  sensors.q = random_posture();
  constexpr double kTick_s = 0.02, kPeriod_s = 4.0, kDelay_s = 3.0;
  double worst_ratio = 0.0;
  for (int k = 0; k <= 2500; ++k) {
    const double t = k * kTick_s;
    sensors.t_s = sensors.imu_t_s = sensors.dvl_t_s = sensors.joints_t_s = t;
    // Broadcasts sent at n·4 s arrive at n·4 + 3 s; the one of 20 s arrives again at 33 s.
    const double since = t - kDelay_s;
    if (since >= 0.0 && std::abs(since / kPeriod_s - std::round(since / kPeriod_s)) < 1e-9) {
      const double t_b = std::round(since / kPeriod_s) * kPeriod_s;
      estimator.receive(RosvBroadcast{G(t_b), v(t_b), t_b, Vector3d::Zero(), t_b, 0});
    }
    if (k == 1650)
      estimator.receive(RosvBroadcast{G(20.0), v(20.0), 20.0, Vector3d::Zero(), 20.0, 0});
    const LocalisationEstimate e = estimator.update(sensors);
    if (t < kDelay_s) {
      EXPECT_EQ(e.G_d_source, EstimateSource::kScenario);
      continue;
    }
    const double age = t - (std::floor((t - kDelay_s) / kPeriod_s + 1e-9) * kPeriod_s);
    ASSERT_NEAR(e.p_W_Gd.age_s, age, 1e-9) << "t = " << t;
    const double error = (e.p_W_Gd.value - G(t)).norm();
    const double bound = 0.5 * a.norm() * age * age + kExact_m;
    ASSERT_LE(error, bound) << "t = " << t << ", age " << age;
    ASSERT_LE(error, (v(t) - v(t - age)).norm() * age + kExact_m);
    worst_ratio = std::max(worst_ratio, error / bound);
  }
  EXPECT_GT(worst_ratio, 0.9);  // the bound is tight, not loose
  EXPECT_EQ(estimator.counters().stale_broadcasts, 1u);
}

// A rigid swarm translates and turns. Vehicle 1 dead-reckons with a noisy DVL (σ per axis,
// one sample per tick Δ) from the scenario's start; the ROSV's fix of vehicle 0 (the
// reference), taken at t_fix between two ticks, arrives a = 3 s later and is carried over to
// vehicle 1 through the object-frame offset at t_fix, then dead-reckoned to now.
//
// Bound on |p̂_W_V − p_W_V| at age T = t − t_anchor, n = T/Δ steps:
//   k·σ·Δ·√(3(n + 2))  the DVL noise (trapezoidal weights ≤ Δ on ≤ n + 2 samples, 3 axes, k = 5)
//   + T·Δ²·|v̈|/12      the trapezoidal rule's truncation (|v̈| = ψ̇³·r for a steady turn)
//   + Δ²·|v̇|/8         the linear interpolation of the odometry at t_fix (|v̇| = ψ̇²·r)
//   + 1e-9.
// Using the fix as if it were current would instead be off by |v|·a ≈ 0.5 m.
TEST_F(LocalisationTest, DeadReckoningFromAnAgedFixStaysWithinTheNoiseBound) {
  Scenario s = skewed_scenario();
  s.vehicles.reference = 0;
  const int self = 1;
  const Vector7d q = random_posture();
  const std::vector<Vector7d> postures(4, q);

  constexpr double kTick_s = 0.02, kSigma_mps = 0.005, kYawRate = 0.03, kK = 5.0;
  constexpr double kFix_s = 2.01, kFixDelay_s = 3.0, kEnd_s = 20.0;
  const Vector3d v_obj(0.15, 0.05, 0.01);
  auto X_W_obj = [&](double t) {
    Isometry3d X = Isometry3d::Identity();
    X.translation() = s.object.initial_position_m + v_obj * t;
    X.linear() = Eigen::AngleAxisd(kYawRate * t, Vector3d::UnitZ()).toRotationMatrix();
    return X;
  };
  // The vehicles sit still in the object frame: read their object-frame poses once.
  const Placement start = place_from_object(s, X_W_obj(0.0), postures);
  const Isometry3d X_obj_Vi = start.X_W_obj.inverse() * start.X_W_V[self];
  const Vector3d p_obj_Vref = start.X_W_obj.inverse() * start.X_W_V[0].translation();
  // Velocity over ground of vehicle 1: the object's, plus the turn about the object origin.
  auto v_W_Vi = [&](double t) -> Vector3d {
    return v_obj + kYawRate * Vector3d::UnitZ().cross(X_W_obj(t).linear() * X_obj_Vi.translation());
  };
  const double r = X_obj_Vi.translation().head<2>().norm();

  DistanceEstimator estimator(s, self);
  estimator.receive(0, VehicleState{1, p_obj_Vref, 0, 0.0});
  std::normal_distribution<double> noise(0.0, kSigma_mps);
  OwnSensors sensors;
  sensors.q = q;
  bool fix_sent = false;
  double error_at_arrival = -1.0;
  for (int k = 0; k * kTick_s <= kEnd_s + 1e-9; ++k) {
    const double t = k * kTick_s;
    const Isometry3d X_W_Vi = X_W_obj(t) * X_obj_Vi;
    if (!fix_sent && t >= kFix_s + kFixDelay_s) {
      const Vector3d p_W_ref = X_W_obj(kFix_s) * p_obj_Vref;
      estimator.receive(
          RosvBroadcast{Vector3d::Zero(), Vector3d::Zero(), kFix_s, p_W_ref, kFix_s, 0});
      fix_sent = true;
    }
    sensors.t_s = sensors.imu_t_s = sensors.dvl_t_s = sensors.joints_t_s = t;
    sensors.R_W_V = X_W_Vi.linear();
    sensors.v_V =
        X_W_Vi.linear().transpose() * v_W_Vi(t) + Vector3d(noise(rng_), noise(rng_), noise(rng_));
    const LocalisationEstimate e = estimator.update(sensors);

    const double anchor_s = fix_sent ? kFix_s : 0.0;
    ASSERT_EQ(e.p_W_V_source, fix_sent ? EstimateSource::kMessage : EstimateSource::kScenario)
        << "t = " << t;
    ASSERT_NEAR(e.p_W_V.age_s, t - anchor_s, 1e-9) << "t = " << t;
    const double T = e.p_W_V.age_s;
    const double n = T / kTick_s;
    const double bound = kK * kSigma_mps * kTick_s * std::sqrt(3.0 * (n + 2.0)) +
                         T * kTick_s * kTick_s * std::pow(kYawRate, 3) * r / 12.0 +
                         kTick_s * kTick_s * kYawRate * kYawRate * r / 8.0 + kExact_m;
    const double error = (e.p_W_V.value - X_W_Vi.translation()).norm();
    ASSERT_LE(error, bound) << "t = " << t << ", age " << T;
    if (fix_sent && error_at_arrival < 0.0) error_at_arrival = error;
    // The peers' world positions carry the same error (d_ij is exact here) and the older age.
    for (const PeerEstimate& peer : e.peers) {
      const Vector3d p_W_Vj =
          X_W_obj(t) * (start.X_W_obj.inverse() * start.X_W_V[peer.index].translation());
      ASSERT_LE((peer.p_W_V.value - p_W_Vj).norm(), bound + 1e-9) << "peer " << peer.index;
      ASSERT_GE(peer.p_W_V.age_s, e.p_W_V.age_s);
    }
  }
  ASSERT_TRUE(fix_sent);
  EXPECT_LT(error_at_arrival, 0.1 * v_W_Vi(kFix_s).norm() * kFixDelay_s);
  EXPECT_NEAR(estimator.update(sensors).fix_offset_age_s, kFix_s, 1e-12);
}

// A peer's arm moves it through the object frame at speed u; its last message is a seconds
// old. d_ij carries that age, and its error is at most u·a.
TEST_F(LocalisationTest, StalePeerMessageIsUsedWithItsAgeAndBoundedError) {
  const Scenario s = skewed_scenario();
  const int self = 3;
  const std::vector<Vector7d> postures(4, random_posture());
  const Placement world = place_from_vehicle(s, self, random_pose(20.0), postures);
  const Vector3d p_obj_V0 = world.X_W_obj.inverse() * world.X_W_V[0].translation();
  const Vector3d u_obj(0.01, -0.02, 0.005);  // [m/s] peer 0's drift in the object frame

  DistanceEstimator estimator(s, self);
  OwnSensors sensors;
  sensors.R_W_V = world.X_W_V[self].linear();
  sensors.q = postures[self];
  for (double t : {0.0, 10.0, 20.0}) {
    estimator.receive(0, VehicleState{1, p_obj_V0 + u_obj * t, 0, t});
  }
  estimator.receive(0, VehicleState{1, Vector3d::Zero(), 0, 15.0});  // out of order: ignored
  for (double t = 20.0; t <= 40.0; t += 2.5) {
    sensors.t_s = sensors.imu_t_s = sensors.joints_t_s = t;
    const LocalisationEstimate e = estimator.update(sensors);
    const PeerEstimate& peer = e.peers.front();
    ASSERT_EQ(peer.index, 0);
    EXPECT_DOUBLE_EQ(peer.p_obj_V.age_s, t - 20.0);
    EXPECT_DOUBLE_EQ(peer.d_W.age_s, t - 20.0);
    const Vector3d d_true =
        world.X_W_V[self].translation() - world.X_W_obj * (p_obj_V0 + u_obj * t);
    EXPECT_LE((peer.d_W.value - d_true).norm(), u_obj.norm() * (t - 20.0) + kExact_m) << t;
  }
  EXPECT_EQ(estimator.counters().stale_peer_messages, 1u);
}

// Sensor samples held across ticks report their ages in every estimate that uses them.
TEST_F(LocalisationTest, HeldSensorSamplesReportTheirAges) {
  const Scenario s = skewed_scenario();
  DistanceEstimator estimator(s, 0);
  const std::vector<Vector3d> p_V_obs{Vector3d(5.0, 1.0, 0.0)};
  OwnSensors sensors;
  sensors.t_s = 1.0;
  sensors.imu_t_s = 0.98;
  sensors.joints_t_s = 0.9;
  sensors.dvl_t_s = 0.8;
  sensors.obstacle_t_s = 0.7;
  sensors.p_V_obs = p_V_obs;
  const LocalisationEstimate e = estimator.update(sensors);
  EXPECT_NEAR(e.X_obj_V.age_s, 0.1, 1e-12);
  EXPECT_NEAR(e.R_W_obj.age_s, 0.1, 1e-12);
  EXPECT_NEAR(e.d_B_EE_W.age_s, 0.1, 1e-12);
  EXPECT_NEAR(e.dvl_age_s, 0.2, 1e-12);
  EXPECT_NEAR(e.d_obs_W.front().age_s, 0.3, 1e-12);
  EXPECT_NEAR(e.peers.front().d_W.age_s, 1.0, 1e-12);  // the scenario's value, from t = 0
}

// ---- error paths ---------------------------------------------------------------------------

TEST_F(LocalisationTest, RefusesBadIndicesAndBadInputs) {
  const Scenario s = skewed_scenario();
  EXPECT_THROW(DistanceEstimator(s, -1), std::invalid_argument);
  EXPECT_THROW(DistanceEstimator(s, 4), std::invalid_argument);
  EXPECT_THROW(DistanceEstimator(s, 0, LocalisationOptions{0.0}), std::invalid_argument);
  Scenario unresolved = s;
  unresolved.object.connection_points.clear();
  EXPECT_THROW(DistanceEstimator(unresolved, 0), std::invalid_argument);

  DistanceEstimator estimator(s, 1);
  EXPECT_THROW(estimator.receive(1, VehicleState{}), std::invalid_argument);
  EXPECT_THROW(estimator.receive(4, VehicleState{}), std::invalid_argument);
  EXPECT_THROW(estimator.receive(0, VehicleState{1, Vector3d(NAN, 0, 0), 0, 0.0}),
               std::invalid_argument);
  RosvBroadcast bad;
  bad.t_fix_s = INFINITY;
  EXPECT_THROW(estimator.receive(bad), std::invalid_argument);

  OwnSensors sensors;
  sensors.t_s = 2.0;
  estimator.update(sensors);
  sensors.t_s = 1.0;
  EXPECT_THROW(estimator.update(sensors), std::invalid_argument);  // time runs backwards
  sensors.t_s = 3.0;
  sensors.R_W_V = 2.0 * Matrix3d::Identity();
  EXPECT_THROW(estimator.update(sensors), std::invalid_argument);  // not a rotation
  sensors.R_W_V = Matrix3d::Identity();
  sensors.q(3) = NAN;
  EXPECT_THROW(estimator.update(sensors), std::invalid_argument);
}

TEST_F(LocalisationTest, FixesOlderThanTheHistoryOrThanTheHeldOneAreCountedNotUsed) {
  const Scenario s = skewed_scenario();
  DistanceEstimator estimator(s, 0, LocalisationOptions{10.0});
  OwnSensors sensors;
  for (int k = 0; k <= 30; ++k) {
    sensors.t_s = k;
    estimator.update(sensors);
  }
  // A fix of t = 5 s is 25 s old: beyond the 10 s history, so the position stays the scenario's.
  estimator.receive(
      RosvBroadcast{Vector3d::Zero(), Vector3d::Zero(), 30.0, Vector3d(1, 2, 3), 5.0, 0});
  sensors.t_s = 31.0;
  LocalisationEstimate e = estimator.update(sensors);
  EXPECT_EQ(estimator.counters().fixes_outside_history, 1u);
  EXPECT_EQ(e.p_W_V_source, EstimateSource::kScenario);
  EXPECT_DOUBLE_EQ(e.p_W_V.age_s, 31.0);

  // A fix inside the history is used (this vehicle is the reference: p_W_V = the fix).
  estimator.receive(
      RosvBroadcast{Vector3d::Zero(), Vector3d::Zero(), 31.0, Vector3d(1, 2, 3), 25.0, 0});
  sensors.t_s = 32.0;
  e = estimator.update(sensors);
  EXPECT_EQ(e.p_W_V_source, EstimateSource::kMessage);
  expect_near(e.p_W_V.value, Vector3d(1, 2, 3), kExact_m, "p_W_V from the fix");
  EXPECT_DOUBLE_EQ(e.p_W_V.age_s, 7.0);

  // An older fix than the held one is counted and ignored.
  estimator.receive(
      RosvBroadcast{Vector3d::Zero(), Vector3d::Zero(), 32.0, Vector3d(9, 9, 9), 24.0, 0});
  e = estimator.update(sensors);
  EXPECT_EQ(estimator.counters().stale_fixes, 1u);
  expect_near(e.p_W_V.value, Vector3d(1, 2, 3), kExact_m, "p_W_V keeps the newer fix");
}

}  // namespace
}  // namespace shoal::vehicle
