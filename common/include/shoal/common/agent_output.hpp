#pragma once
// What an agent produced in tick k (idl/shoal.idl: AgentOutput with its Diagnostics), one plain
// struct for every side: the vehicle and ROSV cores fill it (vehicle::agent_output,
// rosv::agent_output), physics applies and records it, the in-process engine hands it over as
// it is; common/agent_output_messages.hpp is its one IDL codec. An added field is the IDL, this
// struct, the codec and the core that fills it.
#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "shoal/common/acoustic/modem_frame.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal {

// One peer's estimate as an agent holds it (idl PeerEstimate).
struct PeerEstimateFrame {
  lockstep::ProducerId id = 0;
  // [m] the peer's position in the object frame, as received
  Eigen::Vector3d p_obj = Eigen::Vector3d::Zero();
  // [m] d_ij in W
  Eigen::Vector3d d_W = Eigen::Vector3d::Zero();
  // [s] the older of the two estimates' ages
  double age_s = 0.0;
};

// What an agent knew and did in a tick, for the records and the metrics (idl Diagnostics).
struct AgentDiagnostics {
  // [m] own world position estimate, and [s] the age of the fix it was dead-reckoned from
  Eigen::Vector3d p_W_V_est = Eigen::Vector3d::Zero();
  double p_W_V_age_s = 0.0;
  // [m] the desired swarm centre estimate, and [s] its age
  Eigen::Vector3d G_d_est = Eigen::Vector3d::Zero();
  double G_d_age_s = 0.0;
  // [m] own position in the object frame
  Eigen::Vector3d p_obj_V = Eigen::Vector3d::Zero();
  std::vector<PeerEstimateFrame> peers;
  // [m] p_B − p_EE in W
  Eigen::Vector3d d_B_EE = Eigen::Vector3d::Zero();
  bool obstacle_seen = false;
  // [m] p_W_V − p_W_obs of the nearest obstacle point (when seen)
  Eigen::Vector3d d_obs_W = Eigen::Vector3d::Zero();
  // [N] the potential forces on the vehicle in W (eqs. 1–9)
  Eigen::Vector3d f_swarm_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_polygon_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_collision_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_workspace_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_arm_collision_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_obstacle_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_total_W = Eigen::Vector3d::Zero();
  bool thrust_saturated = false;
  // 1 when within limits, else the allocator's common scale factor
  double thrust_scale = 1.0;
  // malformed acoustic frames so far
  std::uint32_t frames_rejected = 0;
  // [m/s] guidance's reference velocity in W (0 in force mode); whether it was speed-limited
  Eigen::Vector3d v_ref_W = Eigen::Vector3d::Zero();
  bool speed_limited = false;
  // the failsafe (vehicle failsafe.hpp): the stage acted on (0 none, 1 hold, 2 abort), its cause
  // (0 none, 1 G_d age, 2 world fix age, 3 peer age, 4 a peer's stage), the peer behind it
  // (producer id, kNoPeer for none) and [s] the oldest of the G_d, world-fix and peer ages
  static constexpr lockstep::ProducerId kNoPeer = 65535;
  std::uint8_t failsafe_stage = 0;
  std::uint8_t failsafe_cause = 0;
  lockstep::ProducerId failsafe_peer = kNoPeer;
  double failsafe_age_s = 0.0;

  // [s] the oldest peer estimate (0 with none): estimates.csv's peer_age_max.
  double peer_age_max_s() const {
    double oldest = 0.0;
    for (const PeerEstimateFrame& peer : peers) oldest = std::max(oldest, peer.age_s);
    return oldest;
  }
};

// Everything an agent produced in tick k. A vehicle (id ≥ 1) commands its thrusters and its
// seven joints; the ROSV (id 0) a velocity and yaw rate, with no thrusts and no joints.
struct AgentOutputFrame {
  lockstep::ProducerId id = 0;
  // [N] one per thruster (vehicles)
  std::vector<double> thrusts_n;
  // [rad/s] commanded joint velocities (vehicles)
  Vector7d qdot_radps = Vector7d::Zero();
  // [m/s], [rad/s] the ROSV's commanded velocity in W and yaw rate
  Eigen::Vector3d v_W_cmd = Eigen::Vector3d::Zero();
  double yaw_rate_cmd_rps = 0.0;
  // leave at t_{k+1}
  std::vector<comms::ModemFrame> frames;
  AgentDiagnostics diag;
};

}  // namespace shoal
