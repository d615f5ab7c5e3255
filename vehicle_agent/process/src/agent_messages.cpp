#include "shoal/vehicle/agent_messages.hpp"

#include <algorithm>

namespace shoal::vehicle {
namespace {

using dds::to_vector3;
using dds::set_vector3;

}  // namespace

AgentOutputMessage::AgentOutputMessage(uint16_t id, lockstep::TickIndex k, const VehicleOutputs& out)
    : thrusts_(out.thrusts_n.data(), out.thrusts_n.data() + out.thrusts_n.size()),
      joints_(out.joint_velocity_radps.data(), out.joint_velocity_radps.data() + 7),
      frames_(out.frames) {
  sample_.id = id;
  sample_.k = k;
  dds::point_sequence(sample_.thrust, std::span<double>(thrusts_));
  dds::point_sequence(sample_.joint_velocity, std::span<double>(joints_));
  frames_.point(sample_);

  // Diagnostics: what the agent knew and did (DESIGN.md, "Run records").
  const LocalisationEstimate& e = out.diag.estimate;
  shoal_msg_Diagnostics& d = sample_.diag;
  set_vector3(d.p_W_V_est, e.p_W_V.value);
  d.p_W_V_age = e.p_W_V.age_s;
  set_vector3(d.G_d_est, e.p_W_Gd.value);
  d.G_d_age = e.p_W_Gd.age_s;
  set_vector3(d.p_obj_V, e.X_obj_V.value.translation());
  peers_.resize(e.peers.size());
  for (size_t i = 0; i < e.peers.size(); ++i) {
    peers_[i].id = static_cast<uint16_t>(e.peers[i].index + 1);
    set_vector3(peers_[i].p_obj, e.peers[i].p_obj_V.value);
    set_vector3(peers_[i].d_W, e.peers[i].d_W.value);
    peers_[i].age = std::max(e.peers[i].p_obj_V.age_s, e.peers[i].d_W.age_s);
  }
  dds::point_sequence(d.peers, std::span<shoal_msg_PeerEstimate>(peers_));
  set_vector3(d.d_B_EE, e.d_B_EE_W.value);
  d.obstacle_seen = !e.d_obs_W.empty();
  if (d.obstacle_seen) set_vector3(d.d_obs_W, e.d_obs_W.front().value);
  const PotentialForces& f = out.diag.forces;
  set_vector3(d.f_swarm_W, f.swarm);
  set_vector3(d.f_polygon_W, f.polygon);
  set_vector3(d.f_collision_W, f.collision);
  set_vector3(d.f_workspace_W, f.workspace);
  set_vector3(d.f_arm_collision_W, f.arm_collision);
  set_vector3(d.f_obstacle_W, f.obstacle);
  set_vector3(d.f_total_W, f.total);
  d.thrust_saturated = out.diag.thrust_saturated;
  d.thrust_scale = out.diag.thrust_scale;
  d.frames_rejected = static_cast<uint32_t>(out.diag.frames_rejected);
  set_vector3(d.v_ref_W, out.diag.v_ref_W);
  d.speed_limited = out.diag.speed_limited;
}

}  // namespace shoal::vehicle
