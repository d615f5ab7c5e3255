#pragma once
// The ROSV's brain as a pure core (DESIGN.md, "Processes", "Who knows the world position",
// "G_d", "Time and the lockstep protocol"): RosvSensors{k} and ModemDeliveries{rosv, k} in,
// the ROSV's share of AgentOutput{k} out. No DDS and no clock of its own; the process shell
// and the in-process engine call step() once per tick, in tick order.
//
// What one tick does, at t_k = k·run.tick_s:
//  1. Estimates. Between fixes the ROSV dead-reckons its position and heading with its own
//     commands of the ticks before (it is a kinematic surface body: physics moves it by the
//     command of tick k−1 over [t_{k−1}, t_k]). A fresh GPS fix resets the position, a fresh
//     heading the heading. Before the first fix: the scenario's initial pose (the first
//     waypoint on the surface, facing along the first leg).
//  2. Reference vehicle. A fresh USBL fix p_R_ref (the reference vehicle in the ROSV frame R)
//     becomes the one world position of eq. 13: p_W_ref = p_W_ROSV + R_W_R(heading)·p_R_ref,
//     stamped with the fix's time t_k. R_W_R = Rz(heading): a level surface vehicle.
//  3. G_d (eq. 14): G_d = η_ROSV(last GPS fix) + (0, 0, rosv.depth_offset_m), stamped with
//     the fix's time, with the track velocity at that time as its velocity; receivers
//     extrapolate. So GPS noise enters G_d as in the paper and nothing else does. Before the
//     first GPS fix: initial_G_d(scenario) at t = 0.
//  4. Command. v_W_cmd = v_track(t_k) + rosv.p_gain_per_s·(p_track(t_k) − p̂_W_ROSV(t_k)),
//     horizontal (z = 0), scaled down as a whole to rosv.max_speed_mps. The yaw-rate command
//     turns the heading towards the current leg's: r = rosv.p_gain_per_s·wrap(ψ_leg − ψ̂),
//     limited to kMaxYawRate_rps (see below).
//  5. Broadcast. One RosvBroadcast (32 bytes, the shared codec) per ROSV slot of
//     comms.schedule: at the first tick whose frames (leaving at t_{k+1}) may start in the
//     slot (comms::may_transmit with the frame's air time), and never again in that slot.
//     No broadcast before the first USBL fix: there is no p_W_ref to send yet, and until the
//     first broadcast the vehicles use the scenario's age-0 estimates (DESIGN.md, "G_d").
//
// Bad input: a sensor value that is flagged fresh but is not finite is refused as if that
// sample had dropped out (the estimate keeps dead-reckoning), counted per sensor in the
// diagnostics and logged at warn level the first time per sensor. A value not flagged fresh
// is never read. A broadcast the codec refuses (a field out of its range, e.g. a position
// beyond ±2000 m from the origin) is not sent, is counted, and is logged at warn level.
// Deliveries are not used yet: they are counted, and frames that do not decode are counted
// as rejected.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "shoal/common/acoustic/modem_frame.hpp"
#include "shoal/common/agent_output.hpp"
#include "shoal/common/acoustic_codec.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/common/sensor_frames.hpp"
#include "shoal/rosv/track.hpp"

namespace shoal::rosv {

// [rad/s] limit of the yaw-rate command (10°/s). TODO(rosv): a scenario value
// (rosv.max_yaw_rate_dps); scenario.hpp has none yet.
inline constexpr double kMaxYawRate_rps = 10.0 * 3.14159265358979323846 / 180.0;

// The ROSV's channel node id (common/acoustic/nodes.hpp: the ROSV is 0).
inline constexpr comms::NodeId kRosvNodeId = 0;

struct RosvInputs {
  RosvSensorFrame sensors;
  // ModemDeliveries{rosv, k}: every frame due at the ROSV by t_k (counted, not used yet)
  std::vector<comms::Delivery> deliveries;
  // the producer id of the vehicle the USBL fixed (RosvSensors.usbl_target); a fix of any but
  // the reference vehicle is refused as if it had dropped out (warned once). Unset: the reference.
  std::optional<lockstep::ProducerId> usbl_target;
};

// Totals since the start of the run.
struct RosvCounters {
  std::uint64_t broadcasts_sent = 0;
  std::uint64_t broadcasts_refused = 0;  // the codec refused the message
  std::uint64_t deliveries_received = 0;
  std::uint64_t frames_rejected = 0;  // delivered frames that did not decode
  std::uint64_t gps_rejected = 0;     // fresh but not finite
  std::uint64_t heading_rejected = 0;
  std::uint64_t usbl_rejected = 0;
};

// What the ROSV knew and did in tick k, for the records (AgentOutput.diag).
struct RosvDiagnostics {
  // [m] own position estimate at t_k (last GPS fix, dead-reckoned); z = 0
  Eigen::Vector3d p_W_rosv_est = Eigen::Vector3d::Zero();
  // [s] age of the fix it was dead-reckoned from (from t = 0 before the first fix)
  double p_W_rosv_age_s = 0.0;
  // [rad] heading estimate at t_k, in (−π, π]
  double heading_est_rad = 0.0;
  // [s] age of the heading it was dead-reckoned from
  double heading_age_s = 0.0;
  // the track at t_k: reference point, velocity, leg
  TrackReference track;
  // [m] p_track − p̂_W_ROSV at t_k, the P term's error
  Eigen::Vector3d track_error_W = Eigen::Vector3d::Zero();
  // the speed limit scaled the command down
  bool speed_limited = false;
  // [m] G_d as broadcast (or as it would be): eq. 14 from the last GPS fix
  Eigen::Vector3d G_d_est = Eigen::Vector3d::Zero();
  // [m/s] its velocity
  Eigen::Vector3d v_G_d_est = Eigen::Vector3d::Zero();
  // [s] its time (the GPS fix's)
  double G_d_t_s = 0.0;
  // [m] the reference vehicle in W from the last USBL fix (eq. 13); unset before the first
  std::optional<Eigen::Vector3d> p_W_ref_est;
  // [s] the fix's time
  double t_fix_s = 0.0;
  RosvCounters counters;
};

struct RosvOutputs {
  // [m/s] commanded velocity of the ROSV in W; z = 0
  Eigen::Vector3d v_W_cmd = Eigen::Vector3d::Zero();
  // [rad/s] commanded yaw rate (about z, down)
  double yaw_rate_cmd_rps = 0.0;
  // frames for the modem; they leave at t_{k+1}. At most one, a RosvBroadcast.
  std::vector<comms::ModemFrame> frames;
  RosvDiagnostics diag;
};

// Tick k's outputs as the AgentOutput carries them (common/agent_output.hpp), id kRosvNodeId.
// The ROSV has no thrusters and no arm (no thrusts, no joint velocities); its diagnostics are
// its own position estimate, G_d as broadcast and the count of rejected frames, the fields that
// fit (the rest stay zero, thrust_scale 1). @pre t_s = t_k, the time of tick k (for G_d's age).
AgentOutputFrame agent_output(double t_s, const RosvOutputs& out);

class RosvAgent final : public lockstep::StepCore<RosvInputs, RosvOutputs> {
 public:
  // @pre scenario is validated (load_scenario*, validated_scenario); codec is the one every
  //   receiver decodes with.
  explicit RosvAgent(const Scenario& scenario, CodecConfig codec = {});

  // Tick k. @throws std::logic_error when k is not after the previous call's k (a caller bug:
  //   the barriers hand ticks over in order, once each).
  RosvOutputs step(lockstep::TickIndex k, const RosvInputs& inputs) override;

 private:
  // The RosvBroadcast of the current estimates; nullopt before the first USBL fix.
  std::optional<RosvBroadcast> broadcast_message() const;
  // G_d and its velocity from the last GPS fix (eq. 14), at t_gps_fix_s_.
  Eigen::Vector3d G_d() const;
  Eigen::Vector3d v_G_d() const;
  void dead_reckon(double t_s);
  void take_sensors(lockstep::TickIndex k, double t_s, const RosvInputs& inputs, RosvDiagnostics& diag);
  void command(double t_s, RosvOutputs& out) const;
  void broadcast(double t_s, RosvOutputs& out);
  void count_deliveries(const std::vector<comms::Delivery>& deliveries);

  // scenario values
  double tick_s_;
  TrackConfig track_;
  RosvConfig rosv_;
  CommsConfig comms_;
  CodecConfig codec_;
  double broadcast_air_time_s_;
  lockstep::ProducerId reference_id_;  // the USBL's vehicle (vehicles.reference + 1)
  bool warned_usbl_target_ = false;

  // estimates
  std::optional<lockstep::TickIndex> last_k_;
  Eigen::Vector3d p_W_rosv_;  // at the last step's t
  double t_position_fix_s_ = 0.0;
  double heading_rad_;
  double t_heading_fix_s_ = 0.0;
  Eigen::Vector3d p_W_gps_fix_;  // the last accepted GPS fix (z = 0)
  double t_gps_fix_s_ = 0.0;
  std::optional<Eigen::Vector3d> p_W_ref_;
  double t_ref_fix_s_ = 0.0;
  // the last command, applied by physics until the next tick
  Eigen::Vector3d v_W_cmd_ = Eigen::Vector3d::Zero();
  double yaw_rate_cmd_rps_ = 0.0;

  // broadcasting
  std::optional<double> last_slot_start_s_;  // the ROSV slot already used
  std::uint32_t broadcast_seq_ = 0;

  RosvCounters counters_;
};

// The ROSV as the runner steps it (common/runner.hpp): its outputs as AgentOutput carries them.
class RosvStep final : public lockstep::StepCore<RosvInputs, AgentOutputFrame> {
 public:
  // @pre tick_s = run.tick_s of the agent's scenario
  RosvStep(RosvAgent& agent, double tick_s) : agent_(agent), tick_s_(tick_s) {}
  AgentOutputFrame step(lockstep::TickIndex k, const RosvInputs& inputs) override {
    return agent_output(static_cast<double>(k) * tick_s_, agent_.step(k, inputs));
  }

 private:
  RosvAgent& agent_;
  double tick_s_;
};

}  // namespace shoal::rosv
