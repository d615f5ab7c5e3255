#pragma once
// The two-stage failsafe of one vehicle, taken at swarm level (issue 14; scenario
// FailsafeConfig; docs/experiments.md, "Failsafes").
//
// Why two stages, and why for the swarm. The paper's controller follows whatever it last
// heard, however old: a vehicle cut off from the ROSV keeps extrapolating G_d (eq. 14) and its
// world fix by dead reckoning, and one cut off from a peer keeps an ever older d_ij
// (eqs. 11–13). As in PX4's and the Crazyflie's link-loss failsafes, the first stage stops
// acting on the stale information and waits for it to come back; the second gives the
// mission up safely. The four vehicles are welded to one object, so a stage taken by one
// vehicle alone would have it pull against the other three: every stage is the swarm's.
//   hold (stage 1): the swarm centre no longer follows G_d; it stays at this vehicle's last
//     estimate of G_d when the stage began, with zero velocity. Formation, collision,
//     workspace and obstacle potentials (eqs. 2–9) act as before, so the swarm comes to rest
//     in formation and still keeps off obstacles. It ends when the information is fresh again.
//   abort (stage 2): from there, a joint ascent at ascent_speed_mps to abort_depth_m, the
//     swarm centre moving straight up; latched, since an aborted mission is not resumed.
// Who triggers: a vehicle enters a stage on its own (its own stage) when the oldest of its G_d
// estimate, its world fix and its peers' positions is older than the stage's threshold, N + 1
// TDMA cycles for N missed cycles (FailsafeConfig says why), or
// when a peer's VehicleState announces that peer's own stage (a stage heard). A vehicle
// announces only its own stage: a stage heard is not passed on, so when the vehicle that
// triggered recovers, the swarm recovers with it one TDMA cycle later instead of holding each
// other forever. A vehicle that is silent altogether is caught by its peers' ages instead.
// Timing: update() is called every tick with that tick's estimate, so a stage begins at the
// first tick whose age exceeds the threshold.
//
// Pure C++ (Eigen + std): the vehicle agent calls it; tests call it directly.
#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/vehicle/localisation.hpp"

namespace shoal::vehicle {

enum class FailsafeStage : std::uint8_t { kNone = 0, kHold = 1, kAbort = 2 };

// What made the stage: the oldest information, or a peer's announcement.
enum class FailsafeCause : std::uint8_t { kNone = 0, kGdAge = 1, kWorldFixAge = 2, kPeerAge = 3, kPeerStage = 4 };

std::string to_string(FailsafeStage stage);
std::string to_string(FailsafeCause cause);

struct FailsafeStatus {
  // the stage the vehicle acts on: the higher of its own and every stage heard
  FailsafeStage stage = FailsafeStage::kNone;
  // its own stage, which it announces
  FailsafeStage own = FailsafeStage::kNone;
  FailsafeCause cause = FailsafeCause::kNone;
  // the peer (vehicle index) whose age or announcement made the stage; -1 for none
  int peer = -1;
  // [s] the oldest of the G_d, world-fix and peer ages at this tick
  double oldest_age_s = 0.0;
  // the swarm centre to steer by while stage != kNone, in W [m], [m/s]
  Eigen::Vector3d p_W_Gd = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_Gd = Eigen::Vector3d::Zero();
};

class Failsafe {
 public:
  // @pre scenario validated (comms.schedule.cycle_s > 0); index in [0, vehicles.count).
  Failsafe(const Scenario& scenario, int index);

  bool enabled() const { return enabled_; }
  // [s] the thresholds: (missed cycles + 1) × comms.schedule.cycle_s (FailsafeConfig says why)
  double hold_after_s() const { return hold_after_s_; }
  double abort_after_s() const { return abort_after_s_; }

  // A peer's announced own stage, from its VehicleState of mission time t_msg_s; an
  // announcement older than the one held for that peer is ignored.
  void hear(int peer_index, FailsafeStage stage, double t_msg_s);

  // Tick t_s: the stage from this tick's estimate and the stages heard. Disabled: always kNone.
  FailsafeStatus update(double t_s, const LocalisationEstimate& estimate);

  FailsafeStage own_stage() const { return own_; }

 private:
  struct Heard {
    FailsafeStage stage = FailsafeStage::kNone;
    double t_msg_s = -1.0;
  };

  bool enabled_;
  double hold_after_s_;
  double abort_after_s_;
  double ascent_speed_mps_;
  double abort_depth_m_;
  std::vector<Heard> heard_;
  FailsafeStage own_ = FailsafeStage::kNone;
  FailsafeStage stage_ = FailsafeStage::kNone;
  // the first peer heard to abort, -1 for none (an abort is latched, heard or own)
  int abort_peer_ = -1;
  // where the swarm centre was held and when the ascent began
  Eigen::Vector3d p_W_hold_ = Eigen::Vector3d::Zero();
  double t_abort_s_ = 0.0;
};

}  // namespace shoal::vehicle
