#include "shoal/common/sample_checks.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>

namespace shoal {
namespace {

// The first non-finite of n values, as "name[i] is nan".
std::optional<std::string> non_finite(const char* name, const double* values, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) {
      return std::string(name) + "[" + std::to_string(i) + "] is " + std::to_string(values[i]);
    }
  }
  return std::nullopt;
}

std::optional<std::string> non_finite(const char* name, double value) {
  if (std::isfinite(value)) return std::nullopt;
  return std::string(name) + " is " + std::to_string(value);
}

template <std::size_t N>
std::optional<std::string> non_finite(const char* name, const double (&values)[N]) {
  return non_finite(name, values, N);
}

// A sequence longer than its IDL bound (only a writer that bypasses the generated code sends one).
template <class Seq>
std::optional<std::string> too_long(const char* name, const Seq& seq, std::size_t bound) {
  if (seq._length <= bound && (seq._length == 0 || seq._buffer != nullptr)) return std::nullopt;
  return std::string(name) + " has " + std::to_string(seq._length) + " elements, more than " + std::to_string(bound);
}

// An IDL string<N> without its terminator within the bound.
template <std::size_t N>
std::optional<std::string> unterminated(const char* name, const char (&field)[N]) {
  if (is_terminated(field)) return std::nullopt;
  return std::string(name) + " is not terminated";
}

// The first of several checks that fails.
template <class... Checks>
std::optional<std::string> first_of(const Checks&... checks) {
  std::optional<std::string> fault;
  ((fault = fault ? fault : checks), ...);
  return fault;
}

std::optional<std::string> frames_fault(const dds_sequence_shoal_msg_ModemFrame& frames) {
  if (auto fault = too_long("frames", frames, shoal_msg_MAX_FRAMES_PER_OUTPUT)) return fault;
  for (std::uint32_t i = 0; i < frames._length; ++i) {
    if (auto fault = too_long("frame payload", frames._buffer[i].payload, shoal_msg_MAX_FRAME_BYTES)) return fault;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> sample_fault(const shoal_msg_AgentOutput& s) {
  if (auto fault = first_of(too_long("thrust", s.thrust, shoal_msg_MAX_THRUSTERS),
                            too_long("joint_velocity", s.joint_velocity, shoal_msg_ARM_JOINTS),
                            too_long("diag.peers", s.diag.peers, shoal_msg_MAX_NODES))) {
    return fault;
  }
  // What physics applies and the channel sends. The diagnostics only go to the records.
  return first_of(non_finite("thrust", s.thrust._buffer, s.thrust._length),
                  non_finite("joint_velocity", s.joint_velocity._buffer, s.joint_velocity._length),
                  non_finite("v_W_cmd", s.v_W_cmd), non_finite("yaw_rate_cmd", s.yaw_rate_cmd), frames_fault(s.frames));
}

std::optional<std::string> sample_fault(const shoal_msg_ModemTransmission& s) { return frames_fault(s.frames); }

std::optional<std::string> sample_fault(const shoal_msg_SensorFrame& s) {
  if (auto fault = too_long("p_V_obs", s.p_V_obs, 24)) return fault;
  return first_of(non_finite("t", s.t), non_finite("rpy_W_V", s.rpy_W_V), non_finite("w_V", s.w_V),
                  non_finite("v_V", s.v_V), non_finite("depth", s.depth), non_finite("q", s.q),
                  non_finite("p_V_obs", s.p_V_obs._buffer, s.p_V_obs._length));
}

std::optional<std::string> sample_fault(const shoal_msg_RosvSensors& s) {
  return first_of(non_finite("t", s.t), non_finite("p_W_gps", s.p_W_gps), non_finite("heading", s.heading),
                  non_finite("p_R_ref", s.p_R_ref));
}

std::optional<std::string> sample_fault(const shoal_msg_ModemDeliveries& s) {
  if (auto fault = too_long("deliveries", s.deliveries, shoal_msg_MAX_DELIVERIES)) return fault;
  for (std::uint32_t i = 0; i < s.deliveries._length; ++i) {
    const shoal_msg_Delivery& d = s.deliveries._buffer[i];
    if (auto fault = first_of(non_finite("t_tx", d.t_tx), non_finite("t_rx", d.t_rx),
                              too_long("frame payload", d.frame.payload, shoal_msg_MAX_FRAME_BYTES))) {
      return fault;
    }
  }
  return std::nullopt;
}

std::optional<std::string> sample_fault(const shoal_msg_GroundTruth& s) {
  if (auto fault = first_of(non_finite("t", s.t), too_long("live", s.live, shoal_msg_MAX_NODES),
                            too_long("transmitted", s.transmitted, shoal_msg_MAX_NODES), too_long("bodies", s.bodies, 128))) {
    return fault;
  }
  for (std::uint32_t i = 0; i < s.bodies._length; ++i) {
    const shoal_msg_BodyState& b = s.bodies._buffer[i];
    if (auto fault = first_of(non_finite("body p_W", b.p_W), non_finite("body q_W", b.q_W),
                              non_finite("body v_W", b.v_W), non_finite("body w_W", b.w_W))) {
      return fault;
    }
  }
  return std::nullopt;
}

std::optional<std::string> sample_fault(const shoal_msg_Tick& s) {
  return first_of(non_finite("t", s.t), too_long("live", s.live, shoal_msg_MAX_NODES));
}

std::optional<std::string> sample_fault(const shoal_msg_ProcessExit& s) { return unterminated("process", s.process); }

std::optional<std::string> sample_fault(const shoal_msg_FaultEvent& s) {
  return first_of(non_finite("t", s.t), unterminated("description", s.description));
}

}  // namespace shoal
