#pragma once
// The transport controller (scenario control.transport, issue 28): the swarm carries one welded
// object, so every vehicle computes one object-level reference from its own estimates and follows
// the velocity that reference gives its own place on the rigid body. A pure core: Eigen only.
// Each part is a documented departure from the paper (docs/scenario.md), with its own key:
//
//   avoidance on the object (object_avoidance): eq. 9, with the paper's k_O and d_O, on
//     d = q − p_obs, from the sensed obstacle point p_obs to the nearest point q of the swarm's
//     envelope: the box, in the object frame, around the object and every vehicle's hull sphere
//     (the arms run between them). The paper's hypothesis gives every vehicle the object's shape
//     and its grasp; eq. 10 and the peers' VehicleStates give the vehicles' places on it.
//   a passing side per obstacle, latched at first sight and kept: head_on_side when the sensed
//     point lies within head_on_band_m of the object's centre line (downstream instead when the
//     shared integral holds a cross-current's drag of head_on_current_n or more), else the side
//     away from it; with side_agreement, the side the lowest-numbered vehicle heard announces
//     for that obstacle instead (VehicleState carries the side each vehicle follows for its newest
//     obstacle, so the side of vehicle 0 is relayed down the numbers: where one vehicle's noisy
//     first sight falls on the other side of a threshold, it follows the others once it hears
//     them; until then, and when frames are lost, it keeps the side it has);
//     and a rotational part: the share `circulation` of eq. 9's braking (its component against
//     the track direction t) is added as a push towards that side, so a head-on obstacle is no
//     saddle where the radial pushes cancel.
//   track keeping: the object's velocity reference, horizontal, in W,
//       v_obj = |v_Gd| t + k_a (s_Gd − s_obj) t − k_e e n + c F_O,   |v_obj| <= v_max
//     with s, e the along-track place and the cross-track error (e > 0 to starboard, n the
//     starboard normal), c the guidance scale; and a force k_I I added on every vehicle alike, I
//     the integral, in W, of the object's error
//     (s_Gd − s) t − e n taken at the USBL fixes only (ObjectFix): every vehicle that heard the
//     same broadcasts sums the same errors, so the four integrals cannot wind up against each
//     other through the welds. I sums only in free water (eq. 9 on the envelope is zero) and
//     while no failsafe stage holds the swarm: it learns the current, not the avoidance; an error
//     larger than integral_zone_m is summed at that size, so I grows at a bounded rate. I turns
//     with the track direction (it holds mostly the swarm's own drag along the track).
//   heading: the formation's heading reference ψ_ref follows the track direction at the object,
//     rate-limited; the formation's yaw rate is ω = ψ̇_ref + k_ψ (ψ_ref − ψ_obj), and a vehicle at
//     p follows v_obj + ω × (p − p_obj), each vehicle's attitude reference turning with ψ_ref.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/common/track_frame.hpp"
#include "shoal/vehicle/localisation.hpp"
#include "shoal/vehicle/potentials.hpp"

namespace shoal::vehicle {

struct TransportInputs {
  // [s] the update time, and since the previous step (0 at the first)
  double t_s = 0.0;
  double dt_s = 0.0;
  // the object's pose in W as this vehicle estimates it (eq. 10 and its own position)
  Eigen::Vector3d p_W_obj = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_W_obj = Eigen::Matrix3d::Identity();
  // [m] every vehicle's position in the object frame, own included (eq. 10, VehicleState)
  std::span<const Eigen::Vector3d> p_obj_vehicles;
  // G_d and its velocity (the estimate, or the failsafe's centre)
  Eigen::Vector3d p_W_Gd = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_Gd = Eigen::Vector3d::Zero();
  // [m] the own sonar's obstacle points in W (eq. 16)
  std::span<const Eigen::Vector3d> p_W_obstacles;
  // the object at the newest fix (localisation)
  std::optional<ObjectFix> object_fix;
  // a failsafe stage holds the swarm: the integral does not sum
  bool holding = false;
};

struct TransportCommand {
  // [m/s] the object's horizontal velocity reference in W (z = 0)
  Eigen::Vector3d v_W_obj = Eigen::Vector3d::Zero();
  // [rad/s] the formation's yaw rate about z (down)
  double yaw_rate_radps = 0.0;
  // [rad] the formation's heading reference
  double yaw_ref_rad = 0.0;
  // [N] eq. 9 on the envelope, summed over the sensed points, with its rotational part, in W
  Eigen::Vector3d f_obstacle_W = Eigen::Vector3d::Zero();
  // [N] the integral's force, added to this vehicle's (the same on every vehicle), in W
  Eigen::Vector3d f_shared_W = Eigen::Vector3d::Zero();
  // the object's place on the track, and its along-track error to G_d [m]
  TrackPoint track;
  double along_error_m = 0.0;
  // the reference was cut to the speed limit
  bool speed_limited = false;
  // [m] the object's position this reference was computed for (the vehicle's estimate, as given)
  Eigen::Vector3d p_W_obj = Eigen::Vector3d::Zero();

  // [m/s] the horizontal velocity reference of a point of the rigid swarm at p_W, given the
  // object's estimated position p_W_obj: v_obj + ω × (p − p_obj).
  Eigen::Vector3d velocity_at(const Eigen::Vector3d& p_W, const Eigen::Vector3d& p_W_obj) const;
};

// One obstacle as the controller remembers it: where it was last sensed and its passing side.
struct LatchedObstacle {
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();  // [m] the latest sensed point
  int ordinal = 0;                                 // its place in the order this vehicle latched them
  PassingSide own_side = PassingSide::kStarboard;  // the side this vehicle latched at first sight
  PassingSide side = PassingSide::kStarboard;      // the side it follows (own, or agreed)
  std::optional<int> agreed_with;                  // the peer whose announced side it follows
  std::uint64_t latched_step = 0;                  // the step that latched it
};

// The side a vehicle announces for its newest obstacle (VehicleState.passing_side and
// obstacle_ordinal; the ordinal travels mod 2).
struct SideAnnouncement {
  int ordinal = 0;
  PassingSide side = PassingSide::kStarboard;
};

class TransportGuidance {
 public:
  // @pre scenario validated; vehicle_index in [0, vehicles.count).
  TransportGuidance(const Scenario& scenario, int vehicle_index);

  TransportCommand step(const TransportInputs& in);

  // A peer's announcement (side_agreement): kept when the peer's index is below this vehicle's
  // and not above that of the peer already heard for the same ordinal (mod 2).
  // @pre peer_index in [0, vehicles.count), not this vehicle's; ordinal in {0, 1}
  void hear_side(int peer_index, const SideAnnouncement& announcement);
  // The side this vehicle follows for its newest latched obstacle (none before the first).
  std::optional<SideAnnouncement> announcement() const;

  // [m] the envelope's box in the object frame, for the vehicles at p_obj_vehicles.
  struct Envelope {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero();
    Eigen::Vector3d hi = Eigen::Vector3d::Zero();
  };
  Envelope envelope(std::span<const Eigen::Vector3d> p_obj_vehicles) const;
  // [N] eq. 9 on the envelope for one sensed point, in W, without the rotational part.
  Eigen::Vector3d envelope_force(const Envelope& box, const Eigen::Vector3d& p_W_obj, const Eigen::Matrix3d& R_W_obj,
                                 const Eigen::Vector3d& p_W_obs) const;

  const std::vector<LatchedObstacle>& latched() const { return latched_; }
  const TransportConfig& config() const { return config_; }
  const Eigen::Vector2d& integral_m_s() const { return integral_m_s_; }

 private:
  // The latched obstacle this point belongs to, latching a new one at first sight.
  const LatchedObstacle& latch(const Eigen::Vector2d& p_W_obs, const Eigen::Vector2d& p_W_obj,
                               const Eigen::Vector2d& n_W);
  void integrate_fix(const TransportInputs& in, bool avoiding);
  // The side each of the two newest obstacles follows: the lowest peer's heard for its ordinal
  // (heard after this vehicle latched the obstacle before it), else its own.
  void resolve_sides();

  TransportConfig config_;
  TrackFrame track_;
  ObstaclePotential obstacle_;
  double speed_per_force_;
  double max_speed_mps_;
  Eigen::Vector3d half_size_obj_;
  double hull_radius_m_;
  double initial_heading_rad_;

  bool started_ = false;
  double along_offset_m_ = 0.0;  // s_obj − s_Gd at the start (the scenario's values)
  double yaw_ref_rad_ = 0.0;
  double track_heading_rad_ = 0.0;  // the track direction the integral was last turned to
  Eigen::Vector2d integral_m_s_ = Eigen::Vector2d::Zero();
  std::optional<double> last_fix_t_s_;
  std::vector<LatchedObstacle> latched_;

  struct Heard {
    int peer = 0;
    PassingSide side = PassingSide::kStarboard;
    std::uint64_t step = 0;  // the step count when it was heard
  };
  int vehicle_index_;
  int vehicle_count_;
  std::uint64_t steps_ = 0;
  std::array<std::optional<Heard>, 2> heard_;  // by ordinal mod 2
};

}  // namespace shoal::vehicle
