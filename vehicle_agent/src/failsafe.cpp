#include "shoal/vehicle/failsafe.hpp"

#include <algorithm>
#include <stdexcept>

namespace shoal::vehicle {

std::string to_string(FailsafeStage stage) {
  switch (stage) {
    case FailsafeStage::kNone: return "none";
    case FailsafeStage::kHold: return "hold";
    case FailsafeStage::kAbort: return "abort";
  }
  return "?";
}

std::string to_string(FailsafeCause cause) {
  switch (cause) {
    case FailsafeCause::kNone: return "none";
    case FailsafeCause::kGdAge: return "G_d age";
    case FailsafeCause::kWorldFixAge: return "world fix age";
    case FailsafeCause::kPeerAge: return "peer age";
    case FailsafeCause::kPeerStage: return "peer stage";
  }
  return "?";
}

Failsafe::Failsafe(const Scenario& scenario, int index)
    : enabled_(scenario.failsafe.enabled),
      hold_after_s_((scenario.failsafe.hold_after_missed_cycles + 1.0) * scenario.comms.schedule.cycle_s),
      abort_after_s_((scenario.failsafe.abort_after_missed_cycles + 1.0) * scenario.comms.schedule.cycle_s),
      ascent_speed_mps_(scenario.failsafe.ascent_speed_mps),
      abort_depth_m_(scenario.failsafe.abort_depth_m),
      heard_(static_cast<std::size_t>(scenario.vehicles.count)) {
  if (index < 0 || index >= scenario.vehicles.count) throw std::invalid_argument("Failsafe: vehicle index out of range");
  if (!(scenario.comms.schedule.cycle_s > 0.0)) throw std::invalid_argument("Failsafe: comms.schedule.cycle_s must be > 0");
}

void Failsafe::hear(int peer_index, FailsafeStage stage, double t_msg_s) {
  if (peer_index < 0 || peer_index >= static_cast<int>(heard_.size())) return;
  Heard& heard = heard_[static_cast<std::size_t>(peer_index)];
  if (t_msg_s <= heard.t_msg_s) return;
  heard = {stage, t_msg_s};
  if (stage == FailsafeStage::kAbort && abort_peer_ < 0) abort_peer_ = peer_index;
}

FailsafeStatus Failsafe::update(double t_s, const LocalisationEstimate& estimate) {
  FailsafeStatus status;
  if (!enabled_) return status;

  // The oldest information the field rests on, and what it is.
  FailsafeCause oldest_cause = FailsafeCause::kGdAge;
  int oldest_peer = -1;
  double oldest_s = estimate.p_W_Gd.age_s;
  if (estimate.p_W_V.age_s > oldest_s) {
    oldest_s = estimate.p_W_V.age_s;
    oldest_cause = FailsafeCause::kWorldFixAge;
  }
  for (const PeerEstimate& peer : estimate.peers) {
    const double age_s = std::max(peer.p_obj_V.age_s, peer.d_W.age_s);
    if (age_s > oldest_s) {
      oldest_s = age_s;
      oldest_cause = FailsafeCause::kPeerAge;
      oldest_peer = peer.index;
    }
  }
  status.oldest_age_s = oldest_s;

  // The own stage: abort is latched, hold lasts while the information is too old.
  if (own_ != FailsafeStage::kAbort) {
    own_ = oldest_s > abort_after_s_ ? FailsafeStage::kAbort
           : oldest_s > hold_after_s_ ? FailsafeStage::kHold
                                      : FailsafeStage::kNone;
  }
  status.own = own_;
  status.stage = own_;
  if (own_ != FailsafeStage::kNone) {
    status.cause = oldest_cause;
    status.peer = oldest_peer;
  }
  // The stages heard: the highest; an abort heard once stays, even if that peer falls silent.
  for (std::size_t j = 0; j < heard_.size(); ++j) {
    if (heard_[j].stage > status.stage) {
      status.stage = heard_[j].stage;
      status.cause = FailsafeCause::kPeerStage;
      status.peer = static_cast<int>(j);
    }
  }
  if (abort_peer_ >= 0 && status.stage != FailsafeStage::kAbort) {
    status.stage = FailsafeStage::kAbort;
    status.cause = FailsafeCause::kPeerStage;
    status.peer = abort_peer_;
  }

  // Where the swarm centre is steered.
  if (stage_ == FailsafeStage::kNone && status.stage != FailsafeStage::kNone) p_W_hold_ = estimate.p_W_Gd.value;
  if (stage_ != FailsafeStage::kAbort && status.stage == FailsafeStage::kAbort) t_abort_s_ = t_s;
  stage_ = status.stage;
  status.p_W_Gd = p_W_hold_;
  if (stage_ == FailsafeStage::kAbort) {
    // z is down (NED): the ascent lowers z, to abort_depth_m at most.
    const double rise_m = std::max(0.0, std::min(ascent_speed_mps_ * (t_s - t_abort_s_), p_W_hold_.z() - abort_depth_m_));
    status.p_W_Gd.z() -= rise_m;
    if (p_W_hold_.z() - rise_m > abort_depth_m_) status.v_W_Gd.z() = -ascent_speed_mps_;
  }
  return status;
}

}  // namespace shoal::vehicle
