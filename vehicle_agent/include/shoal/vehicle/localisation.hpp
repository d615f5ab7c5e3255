#pragma once
// Distance estimation of one I-AUV (the paper's eqs. 10–16 and Table 1), implemented as the
// geometry of DESIGN.md ("Reading the paper: decisions", Localisation, Who knows the world
// position, G_d) rather than the printed formulas, which carry sign slips. A pure core:
// Eigen and the standard library only; the agent moves sensor samples and decoded acoustic
// messages in and the estimates out.
//
// Frames (DESIGN.md, "Frames and names"): W world (NED), V the vehicle (SNAME), B the arm
// base (X_V_B, the scenario's vehicles.arm.mount), EE the end-effector (X_B_EE(q), Table 2),
// CP_i the connection point of vehicle i (X_obj_CPi), obj the object. X_CP_EE is the grasp.
//
//   eq. 10      X_obj_Vi = X_obj_CPi · X_CP_EE · X_B_EE(q)⁻¹ · X_V_B⁻¹
//   eqs. 11–12  d_ij = p_W_Vi − p_W_Vj = R_W_obj (p_obj_Vi − p_obj_Vj),
//               R_W_obj = R_W_Vi · R_Vi_obj (own IMU and eq. 10)
//   eq. 13      p_W_Vj = p_W_Vi − d_ij
//   eq. 14      G_d(t) = G_d(t_s) + v_W_Gd · (t − t_s), from the ROSV's latest broadcast
//   eq. 15      p_B − p_EE = −R_W_V R_V_B p_B_EE(q)             (in W)
//   eq. 16      p_W_V − p_W_obs = −R_W_V p_V_obs                 (in W, one per sensed point)
//
// World position (DESIGN.md, "Who knows the world position"): the ROSV broadcasts the USBL fix
// p_W_ref of the reference vehicle (scenario vehicles.reference) with its time t_fix. At t_fix
// the own position is p_W_Vi(t_fix) = p_W_ref − R_W_obj(t_fix)(p_obj_ref − p_obj_Vi(t_fix))
// (eq. 13 with the reference as i), and from there it is dead-reckoned with the DVL (velocity
// over ground in V, rotated into W by the IMU attitude, integrated by the trapezoidal rule).
// A fix arrives seconds after t_fix, so the estimator keeps a short history of its odometry,
// R_W_obj and p_obj_Vi and anchors the fix at t_fix, not at its arrival.
//
// Before the first broadcast the scenario's initial values are age-0 estimates at t = 0
// (DESIGN.md, "G_d"): the object at object.initial_position_m, level, x_obj along the track's
// first leg; the own position from there through eq. 10; G_d = initial_G_d() moving along the
// first leg at track.speed_mps; and each peer in the same arm posture relative to its
// connection point as this vehicle's first measured posture (a homogeneous swarm; the
// physics' initial IK posture is not a scenario value). These are marked EstimateSource::kScenario
// and age from t = 0 like any other estimate.
//
// Ages: every estimate is an Aged<T> whose age_s [s] is the update time minus the time of
// the oldest information it rests on; stale information is used with its age known, never
// replaced or dropped silently.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "shoal/common/acoustic_codec.hpp"
#include "shoal/common/arm_kinematics.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal::vehicle {

// A value and how old the information behind it is.
template <class T>
struct Aged {
  T value{};
  // [s] update time minus the time of the oldest measurement or message it rests on; >= 0
  // when every input time is no later than the update time
  double age_s = 0.0;
};

// Where an estimate comes from.
enum class EstimateSource : std::uint8_t {
  kScenario,  // the scenario's initial values (no broadcast or peer message yet)
  kMessage,   // an acoustic message (RosvBroadcast or VehicleState)
};

// This vehicle's latest sensor samples, each with the mission time it was taken at (the agent
// holds a sample across ticks without a fresh one; its age is then t_s − *_t_s).
struct OwnSensors {
  // [s] the update time; >= the previous update's, finite
  double t_s = 0.0;
  // IMU attitude R_W_V (orthonormal) and its sample time [s]
  Eigen::Matrix3d R_W_V = Eigen::Matrix3d::Identity();
  double imu_t_s = 0.0;
  // DVL bottom lock: velocity over ground in V [m/s], and its sample time [s]
  Eigen::Vector3d v_V = Eigen::Vector3d::Zero();
  double dvl_t_s = 0.0;
  // joint encoders q [rad], and their sample time [s]
  Vector7d q = Vector7d::Zero();
  double joints_t_s = 0.0;
  // obstacle sensor: sensed points in V [m] (empty = none seen), and their sample time [s]
  std::span<const Eigen::Vector3d> p_V_obs;
  double obstacle_t_s = 0.0;
};

// What this vehicle knows of one peer j.
struct PeerEstimate {
  // vehicle index j in [0, vehicles.count), != own index
  int index = 0;
  EstimateSource source = EstimateSource::kScenario;
  // p_obj_Vj as received (or the scenario's), aged by its message time
  Aged<Eigen::Vector3d> p_obj_V;
  // d_ij = p_W_Vi − p_W_Vj in W [m] (eqs. 11–12); age of p_obj_V or of the own pose, the older
  Aged<Eigen::Vector3d> d_W;
  // p_W_Vj = p_W_Vi − d_ij [m] (eq. 13); age of the own world position or of d_W, the older
  Aged<Eigen::Vector3d> p_W_V;
};

// The object's position in W at a fix: p_W_ref − R_W_obj(t_fix)·p_obj_ref (eq. 13 with the
// reference vehicle as i, and eq. 10 back to the object's origin). Every vehicle that heard the
// broadcast and the reference's VehicleState computes the same point, up to its own R_W_obj.
struct ObjectFix {
  Eigen::Vector3d p_W_obj = Eigen::Vector3d::Zero();  // [m]
  double t_fix_s = 0.0;                                // [s]
};

// Everything one update estimates; positions in m, velocities in m/s.
struct LocalisationEstimate {
  // [s] the update time
  double t_s = 0.0;
  // X_obj_Vi (eq. 10); age of the joint sample
  Aged<Eigen::Isometry3d> X_obj_V{Eigen::Isometry3d::Identity(), 0.0};
  // R_W_obj = R_W_Vi · R_Vi_obj; age of the IMU or joint sample, the older
  Aged<Eigen::Matrix3d> R_W_obj{Eigen::Matrix3d::Identity(), 0.0};
  // own world position; age = t − t_fix of the fix it was dead-reckoned from (t − 0 for the
  // scenario's initial position)
  EstimateSource p_W_V_source = EstimateSource::kScenario;
  Aged<Eigen::Vector3d> p_W_V;
  // [s] |t_fix − t_msg|: how far apart in time the fix and the reference vehicle's
  // object-frame position it was carried over with were (VehicleState or scenario value);
  // 0 when this vehicle is the reference or for the scenario's initial position
  double fix_offset_age_s = 0.0;
  // [s] age of the DVL sample the last dead-reckoning step used
  double dvl_age_s = 0.0;
  // the object at the newest fix applied; nullopt before the first
  std::optional<ObjectFix> object_fix;
  // G_d(t) (eq. 14) and its velocity, extrapolated from the latest broadcast; age t − t_s
  EstimateSource G_d_source = EstimateSource::kScenario;
  Aged<Eigen::Vector3d> p_W_Gd;
  Eigen::Vector3d v_W_Gd = Eigen::Vector3d::Zero();
  // one entry per peer, in index order
  std::vector<PeerEstimate> peers;
  // p_B − p_EE in W (eq. 15); age of the IMU or joint sample, the older
  Aged<Eigen::Vector3d> d_B_EE_W;
  // p_W_V − p_W_obs in W for every sensed point, in the sensor's order (eq. 16); age of the
  // IMU or obstacle sample, the older
  std::vector<Aged<Eigen::Vector3d>> d_obs_W;
};

// Counters of inputs the estimator did not use, and why (for the diagnostics).
struct LocalisationCounters {
  // broadcasts whose t_s was not newer than the G_d already held
  std::uint64_t stale_broadcasts = 0;
  // fixes whose t_fix was not newer than the fix already held
  std::uint64_t stale_fixes = 0;
  // fixes whose t_fix was older than the kept history (options.history_s): there is no
  // odometry to carry them to now (a fix stamped after the latest update waits for it)
  std::uint64_t fixes_outside_history = 0;
  // peer messages not newer than the one already held
  std::uint64_t stale_peer_messages = 0;
};

struct LocalisationOptions {
  // [s] how far back the odometry history reaches, so a fix that took this long to arrive
  // can still be anchored at its t_fix; > 0. At 80 bps a TDMA cycle of five nodes is > 16 s.
  double history_s = 120.0;
};

// The distance estimator of one vehicle. Call receive() for every decoded message of a tick,
// then update() with the tick's sensors; messages take effect in that update.
class DistanceEstimator {
 public:
  // `scenario`: a loaded (validated) scenario; `self_index`: this vehicle's index i in
  // [0, vehicles.count). Throws std::invalid_argument for an index outside that range,
  // connection points not one per vehicle, or options.history_s <= 0.
  DistanceEstimator(const Scenario& scenario, int self_index, LocalisationOptions options = {});

  // A peer's VehicleState; `peer_index` is the sender's vehicle index j (the agent maps the
  // codec's sender_id to it). A message not newer than the one held for j is counted and
  // ignored. Throws std::invalid_argument for j outside [0, count), j == self, or a non-finite
  // position or time.
  void receive(int peer_index, const VehicleState& message);
  // The ROSV's broadcast: G_d with its velocity and time, and the reference fix with t_fix.
  // Each part replaces what is held only when newer. Throws std::invalid_argument for
  // non-finite fields.
  void receive(const RosvBroadcast& message);

  // Advances the dead reckoning to sensors.t_s, applies a pending fix and returns every
  // estimate. Throws std::invalid_argument for non-finite inputs or a t_s before the
  // previous update's.
  LocalisationEstimate update(const OwnSensors& sensors);

  const LocalisationCounters& counters() const { return counters_; }
  int self_index() const { return self_; }

 private:
  // One instant of the own odometry: ∫ v_W dt since the first update, and the pose in the
  // object frame at that instant.
  struct HistorySample {
    double t_s = 0.0;
    Eigen::Vector3d odometry_W = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q_W_obj = Eigen::Quaterniond::Identity();
    Eigen::Vector3d p_obj_V = Eigen::Vector3d::Zero();
  };
  // The world position at one instant and the odometry there.
  struct Anchor {
    EstimateSource source = EstimateSource::kScenario;
    double t_s = 0.0;
    Eigen::Vector3d p_W_V = Eigen::Vector3d::Zero();
    Eigen::Vector3d odometry_W = Eigen::Vector3d::Zero();
    double offset_age_s = 0.0;
  };
  struct PeerMessage {
    EstimateSource source = EstimateSource::kScenario;
    Eigen::Vector3d p_obj_V = Eigen::Vector3d::Zero();
    double t_s = 0.0;
  };
  struct GdMessage {
    EstimateSource source = EstimateSource::kScenario;
    Eigen::Vector3d p_W_Gd = Eigen::Vector3d::Zero();
    Eigen::Vector3d v_W_Gd = Eigen::Vector3d::Zero();
    double t_s = 0.0;
  };
  struct Fix {
    Eigen::Vector3d p_W_ref = Eigen::Vector3d::Zero();
    double t_fix_s = 0.0;
  };

  // eq. 10 for vehicle `index` with its end-effector at X_B_EE.
  Eigen::Isometry3d X_obj_V(int index, const Eigen::Isometry3d& X_B_EE) const;
  // The first update: the scenario's initial estimates.
  void start(const OwnSensors& sensors, const Eigen::Isometry3d& X_B_EE,
             const Eigen::Isometry3d& X_obj_Vi);
  // Appends the history sample at `sensors.t_s` after one trapezoidal odometry step.
  void advance(const OwnSensors& sensors, const Eigen::Matrix3d& R_W_obj,
               const Eigen::Vector3d& p_obj_Vi);
  // The history at time t (odometry interpolated linearly, R_W_obj by slerp, p_obj_Vi
  // linearly), or nothing outside the kept history.
  std::optional<HistorySample> history_at(double t_s) const;
  // Anchors the pending fix at its t_fix if the history reaches it.
  void apply_pending_fix();

  int self_ = 0;
  int reference_ = 0;
  LocalisationOptions options_;
  ArmKinematics arm_;
  Eigen::Isometry3d X_V_B_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_CP_EE_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> X_obj_CP_;
  Eigen::Isometry3d X_W_obj_initial_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_W_track_ = Eigen::Vector3d::Zero();

  bool started_ = false;
  Eigen::Vector3d last_v_W_ = Eigen::Vector3d::Zero();
  std::deque<HistorySample> history_;
  Anchor anchor_;
  std::optional<Fix> pending_fix_;
  std::optional<double> held_fix_t_s_;
  std::optional<ObjectFix> object_fix_;
  GdMessage G_d_;
  std::vector<std::optional<PeerMessage>> peers_;  // by index; nullopt for self
  LocalisationCounters counters_;
};

}  // namespace shoal::vehicle
