#include "shoal/rosv/rosv_messages.hpp"

namespace shoal::rosv {
namespace {

using dds::to_vector3;
using dds::set_vector3;

}  // namespace

RosvOutputMessage::RosvOutputMessage(lockstep::TickIndex k, double t_s, const RosvOutputs& out)
    : frames_(out.frames) {
  sample_.id = kRosvNodeId;
  sample_.k = k;
  set_vector3(sample_.v_W_cmd, out.v_W_cmd);
  sample_.yaw_rate_cmd = out.yaw_rate_cmd_rps;
  frames_.point(sample_);

  // Diagnostics: what the ROSV knew (DESIGN.md, "Run records").
  const RosvDiagnostics& e = out.diag;
  shoal_msg_Diagnostics& d = sample_.diag;
  set_vector3(d.p_W_V_est, e.p_W_rosv_est);
  d.p_W_V_age = e.p_W_rosv_age_s;
  set_vector3(d.G_d_est, e.G_d_est);  // eq. 14, from the last GPS fix
  d.G_d_age = t_s - e.G_d_t_s;
  d.thrust_scale = 1.0;  // no thrusters, so never scaled
  d.frames_rejected = static_cast<uint32_t>(e.counters.frames_rejected);
}

}  // namespace shoal::rosv
