#include "shoal/common/agent_output_messages.hpp"

#include <algorithm>
#include <span>

namespace shoal {

using dds::set_vector3;
using dds::to_vector3;

AgentOutputSample::AgentOutputSample(lockstep::TickIndex k, const AgentOutputFrame& frame)
    : thrusts_(frame.thrusts_n), frames_(frame.frames) {
  sample_.id = frame.id;
  sample_.k = static_cast<std::uint32_t>(k);
  if (!thrusts_.empty()) joints_.assign(frame.qdot_radps.data(), frame.qdot_radps.data() + 7);
  dds::point_sequence(sample_.thrust, std::span<double>(thrusts_));
  dds::point_sequence(sample_.joint_velocity, std::span<double>(joints_));
  set_vector3(sample_.v_W_cmd, frame.v_W_cmd);
  sample_.yaw_rate_cmd = frame.yaw_rate_cmd_rps;
  frames_.point(sample_);

  const AgentDiagnostics& e = frame.diag;
  shoal_msg_Diagnostics& d = sample_.diag;
  set_vector3(d.p_W_V_est, e.p_W_V_est);
  d.p_W_V_age = e.p_W_V_age_s;
  set_vector3(d.G_d_est, e.G_d_est);
  d.G_d_age = e.G_d_age_s;
  set_vector3(d.p_obj_V, e.p_obj_V);
  peers_.resize(e.peers.size());
  for (std::size_t i = 0; i < e.peers.size(); ++i) {
    peers_[i].id = e.peers[i].id;
    set_vector3(peers_[i].p_obj, e.peers[i].p_obj);
    set_vector3(peers_[i].d_W, e.peers[i].d_W);
    peers_[i].age = e.peers[i].age_s;
  }
  dds::point_sequence(d.peers, std::span<shoal_msg_PeerEstimate>(peers_));
  set_vector3(d.d_B_EE, e.d_B_EE);
  d.obstacle_seen = e.obstacle_seen;
  set_vector3(d.d_obs_W, e.d_obs_W);
  set_vector3(d.f_swarm_W, e.f_swarm_W);
  set_vector3(d.f_polygon_W, e.f_polygon_W);
  set_vector3(d.f_collision_W, e.f_collision_W);
  set_vector3(d.f_workspace_W, e.f_workspace_W);
  set_vector3(d.f_arm_collision_W, e.f_arm_collision_W);
  set_vector3(d.f_obstacle_W, e.f_obstacle_W);
  set_vector3(d.f_total_W, e.f_total_W);
  d.thrust_saturated = e.thrust_saturated;
  d.thrust_scale = e.thrust_scale;
  d.frames_rejected = e.frames_rejected;
  set_vector3(d.v_ref_W, e.v_ref_W);
  d.speed_limited = e.speed_limited;
  d.failsafe_stage = e.failsafe_stage;
  d.failsafe_cause = e.failsafe_cause;
  d.failsafe_peer = e.failsafe_peer;
  d.failsafe_age = e.failsafe_age_s;
}

AgentOutputFrame to_frame(const shoal_msg_AgentOutput& sample) {
  AgentOutputFrame r;
  r.id = sample.id;
  const auto thrusts = dds::sequence_view(sample.thrust);
  r.thrusts_n.assign(thrusts.begin(), thrusts.end());
  const auto qdot = dds::sequence_view(sample.joint_velocity);
  for (std::size_t j = 0; j < std::min<std::size_t>(qdot.size(), 7); ++j) {
    r.qdot_radps(static_cast<Eigen::Index>(j)) = qdot[j];
  }
  r.v_W_cmd = to_vector3(sample.v_W_cmd);
  r.yaw_rate_cmd_rps = sample.yaw_rate_cmd;
  for (const shoal_msg_ModemFrame& f : dds::sequence_view(sample.frames)) r.frames.push_back(comms::to_frame(f));
  const shoal_msg_Diagnostics& d = sample.diag;
  AgentDiagnostics& e = r.diag;
  e.p_W_V_est = to_vector3(d.p_W_V_est);
  e.p_W_V_age_s = d.p_W_V_age;
  e.G_d_est = to_vector3(d.G_d_est);
  e.G_d_age_s = d.G_d_age;
  e.p_obj_V = to_vector3(d.p_obj_V);
  for (const shoal_msg_PeerEstimate& peer : dds::sequence_view(d.peers)) {
    e.peers.push_back({.id = peer.id, .p_obj = to_vector3(peer.p_obj), .d_W = to_vector3(peer.d_W), .age_s = peer.age});
  }
  e.d_B_EE = to_vector3(d.d_B_EE);
  e.obstacle_seen = d.obstacle_seen;
  e.d_obs_W = to_vector3(d.d_obs_W);
  e.f_swarm_W = to_vector3(d.f_swarm_W);
  e.f_polygon_W = to_vector3(d.f_polygon_W);
  e.f_collision_W = to_vector3(d.f_collision_W);
  e.f_workspace_W = to_vector3(d.f_workspace_W);
  e.f_arm_collision_W = to_vector3(d.f_arm_collision_W);
  e.f_obstacle_W = to_vector3(d.f_obstacle_W);
  e.f_total_W = to_vector3(d.f_total_W);
  e.thrust_saturated = d.thrust_saturated;
  e.thrust_scale = d.thrust_scale;
  e.frames_rejected = d.frames_rejected;
  e.v_ref_W = to_vector3(d.v_ref_W);
  e.speed_limited = d.speed_limited;
  e.failsafe_stage = d.failsafe_stage;
  e.failsafe_cause = d.failsafe_cause;
  e.failsafe_peer = d.failsafe_peer;
  e.failsafe_age_s = d.failsafe_age;
  return r;
}

}  // namespace shoal
