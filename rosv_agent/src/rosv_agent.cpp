#include "shoal/rosv/rosv_agent.hpp"

#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "shoal/common/acoustic/tdma.hpp"
#include "shoal/common/frames.hpp"

namespace shoal::rosv {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSlotTolerance_s = 1e-9;

// (−π, π]
double wrap_angle(double angle_rad) {
  double wrapped = std::remainder(angle_rad, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

Eigen::Vector3d on_surface(const Eigen::Vector3d& p_W) { return {p_W.x(), p_W.y(), 0.0}; }

// A fresh value that is not finite is refused as a dropout; warns the first time per sensor.
bool accept(bool finite, const char* sensor, double t_s, std::uint64_t& rejected) {
  if (finite) return true;
  if (rejected++ == 0) {
    spdlog::warn(
        "rosv: refused a non-finite {} sample at t = {} s (treated as a dropout; "
        "further ones are only counted)",
        sensor, t_s);
  }
  return false;
}

}  // namespace

RosvAgent::RosvAgent(const Scenario& scenario, CodecConfig codec)
    : tick_s_(scenario.run.tick_s),
      track_(scenario.track),
      rosv_(scenario.rosv),
      comms_(scenario.comms),
      codec_(codec),
      broadcast_air_time_s_(
          air_time_s(scenario.comms.modem, static_cast<int>(kRosvBroadcastFrameBytes))),
      reference_id_(static_cast<lockstep::ProducerId>(scenario.vehicles.reference + 1)),
      p_W_rosv_(on_surface(initial_G_d(scenario))),
      heading_rad_(wrap_angle(initial_heading_rad(scenario.track))),
      p_W_gps_fix_(p_W_rosv_) {}

RosvOutputs RosvAgent::step(lockstep::TickIndex k, const RosvInputs& inputs) {
  if (last_k_ && k <= *last_k_) {
    throw std::logic_error("RosvAgent::step: tick " + std::to_string(k) +
                           " is not after the previous tick " + std::to_string(*last_k_));
  }
  const double t_s = static_cast<double>(k) * tick_s_;
  dead_reckon(t_s);
  last_k_ = k;

  RosvOutputs out;
  take_sensors(k, t_s, inputs, out.diag);
  count_deliveries(inputs.deliveries);
  command(t_s, out);
  v_W_cmd_ = out.v_W_cmd;
  yaw_rate_cmd_rps_ = out.yaw_rate_cmd_rps;
  broadcast(t_s, out);

  out.diag.counters = counters_;
  return out;
}

// Physics moved the ROSV by the last command since the last tick (a kinematic body).
void RosvAgent::dead_reckon(double t_s) {
  if (!last_k_) return;  // the first tick: the initial pose is the estimate at t_k
  const double dt_s = t_s - static_cast<double>(*last_k_) * tick_s_;
  p_W_rosv_ += v_W_cmd_ * dt_s;
  heading_rad_ = wrap_angle(heading_rad_ + yaw_rate_cmd_rps_ * dt_s);
}

void RosvAgent::take_sensors(lockstep::TickIndex k, double t_s, const RosvInputs& inputs, RosvDiagnostics& diag) {
  const RosvSensorFrame& sensors = inputs.sensors;
  if (sensors.gps_fresh &&
      accept(sensors.p_W_gps.head<2>().allFinite(), "GPS", t_s, counters_.gps_rejected)) {
    p_W_gps_fix_ = on_surface(sensors.p_W_gps);
    t_gps_fix_s_ = t_s;
    p_W_rosv_ = p_W_gps_fix_;
    t_position_fix_s_ = t_s;
  }
  if (sensors.heading_fresh &&
      accept(std::isfinite(sensors.heading_rad), "heading", t_s, counters_.heading_rejected)) {
    heading_rad_ = wrap_angle(sensors.heading_rad);
    t_heading_fix_s_ = t_s;
  }
  // eq. 13's one world position, from the pose estimate at the fix's time.
  bool usbl_fresh = sensors.usbl_fresh;
  if (usbl_fresh && inputs.usbl_target && *inputs.usbl_target != reference_id_) {
    usbl_fresh = false;
    if (!warned_usbl_target_) {
      spdlog::warn("tick {}: USBL fix of producer {} refused: the reference vehicle is producer {}", k,
                   *inputs.usbl_target, reference_id_);
      warned_usbl_target_ = true;
    }
  }
  if (usbl_fresh &&
      accept(sensors.p_R_ref.allFinite(), "USBL", t_s, counters_.usbl_rejected)) {
    p_W_ref_ = p_W_rosv_ + rotation_z(heading_rad_) * sensors.p_R_ref;  // R_W_R: level
    t_ref_fix_s_ = t_s;
  }

  diag.p_W_rosv_est = p_W_rosv_;
  diag.p_W_rosv_age_s = t_s - t_position_fix_s_;
  diag.heading_est_rad = heading_rad_;
  diag.heading_age_s = t_s - t_heading_fix_s_;
  // eq. 14 from the last GPS fix (or the initial pose), with the track velocity at its time.
  diag.G_d_est = G_d();
  diag.v_G_d_est = v_G_d();
  diag.G_d_t_s = t_gps_fix_s_;
  diag.p_W_ref_est = p_W_ref_;
  diag.t_fix_s = t_ref_fix_s_;
}

void RosvAgent::command(double t_s, RosvOutputs& out) const {
  RosvDiagnostics& diag = out.diag;
  diag.track = track_reference(track_, t_s);

  // Track velocity plus a P term on the position error (DESIGN.md, "G_d"), horizontal.
  diag.track_error_W = on_surface(diag.track.p_W - p_W_rosv_);
  Eigen::Vector3d v_W = diag.track.v_W + rosv_.p_gain_per_s * diag.track_error_W;
  const double speed_mps = v_W.norm();
  diag.speed_limited = speed_mps > rosv_.max_speed_mps;
  if (diag.speed_limited) v_W *= rosv_.max_speed_mps / speed_mps;  // direction kept
  out.v_W_cmd = v_W;

  // Turn towards the current leg's heading.
  const double heading_error_rad = wrap_angle(diag.track.heading_rad - heading_rad_);
  out.yaw_rate_cmd_rps =
      std::clamp(rosv_.p_gain_per_s * heading_error_rad, -kMaxYawRate_rps, kMaxYawRate_rps);
}

// eq. 14: G_d = η_ROSV + G_d−ROSV, a constant depth offset below the last GPS fix.
Eigen::Vector3d RosvAgent::G_d() const {
  return p_W_gps_fix_ + Eigen::Vector3d(0.0, 0.0, rosv_.depth_offset_m);
}

// G_d moves with the track (DESIGN.md, "G_d"): the track velocity at the fix's time.
Eigen::Vector3d RosvAgent::v_G_d() const { return track_reference(track_, t_gps_fix_s_).v_W; }

std::optional<RosvBroadcast> RosvAgent::broadcast_message() const {
  if (!p_W_ref_) return std::nullopt;
  RosvBroadcast message;
  message.p_W_Gd = G_d();
  message.v_W_Gd = v_G_d();
  message.t_s = t_gps_fix_s_;
  message.p_W_ref = *p_W_ref_;  // eq. 13
  message.t_fix_s = t_ref_fix_s_;
  message.seq = static_cast<std::uint8_t>(broadcast_seq_);  // wraps at 2^8 (codec)
  return message;
}

// Once per ROSV slot, at the first tick whose frame (leaving at t_{k+1}) fits in the slot.
void RosvAgent::broadcast(double t_s, RosvOutputs& out) {
  const std::optional<RosvBroadcast> message = broadcast_message();
  if (!message) return;
  const double t_tx_s = t_s + tick_s_;
  if (!comms::may_transmit(comms_, kRosvNode, t_tx_s, broadcast_air_time_s_)) return;
  const std::optional<double> slot_start_s =
      comms::slot_start_s(comms_.schedule, kRosvNode, t_tx_s);
  if (!slot_start_s) return;  // may_transmit implies a slot; kept for safety
  if (last_slot_start_s_ && std::abs(*slot_start_s - *last_slot_start_s_) < kSlotTolerance_s) {
    return;  // this slot's broadcast went already
  }
  last_slot_start_s_ = *slot_start_s;

  comms::ModemFrame frame;
  try {
    frame.payload = encode(*message, codec_);
  } catch (const std::invalid_argument& error) {
    if (counters_.broadcasts_refused++ == 0) {
      spdlog::warn(
          "rosv: broadcast at t = {} s not sent, the codec refused it: {} (further "
          "ones are only counted)",
          t_tx_s, error.what());
    }
    return;
  }
  frame.src = kRosvNodeId;
  frame.dst = comms::kBroadcast;
  frame.seq = broadcast_seq_++;
  out.frames.push_back(std::move(frame));
  ++counters_.broadcasts_sent;
}

void RosvAgent::count_deliveries(const std::vector<comms::Delivery>& deliveries) {
  for (const comms::Delivery& delivery : deliveries) {
    ++counters_.deliveries_received;
    if (!decode(delivery.frame.payload, codec_).ok()) ++counters_.frames_rejected;
  }
}

AgentOutputFrame agent_output(double t_s, const RosvOutputs& out) {
  AgentOutputFrame r;
  r.id = kRosvNodeId;
  r.v_W_cmd = out.v_W_cmd;
  r.yaw_rate_cmd_rps = out.yaw_rate_cmd_rps;
  r.frames = out.frames;
  // Diagnostics: what the ROSV knew (DESIGN.md, "Run records").
  const RosvDiagnostics& e = out.diag;
  r.diag.p_W_V_est = e.p_W_rosv_est;
  r.diag.p_W_V_age_s = e.p_W_rosv_age_s;
  r.diag.G_d_est = e.G_d_est;  // eq. 14, from the last GPS fix
  r.diag.G_d_age_s = t_s - e.G_d_t_s;
  r.diag.thrust_scale = 1.0;  // no thrusters, so never scaled
  r.diag.frames_rejected = static_cast<std::uint32_t>(e.counters.frames_rejected);
  return r;
}

}  // namespace shoal::rosv
