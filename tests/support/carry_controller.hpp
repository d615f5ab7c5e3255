#pragma once
// The test controller of issue 3: feed-forward plus PD on formation and track, reading the
// World's truth, so the carry tests need not wait for the vehicle agent. Not the paper's method
// (no potentials, no estimation): a rigid formation driven along the track.
//
// Reference: vehicle i's initial pose X_W_Vi(0) carried along the track's first leg (unit u,
// level) by s(t), which starts smoothly and reaches track.speed_mps after ramp_s:
//   v_ref(t) = V·(1 − cos(π·t/T))/2 for t < T, V after;  p_ref_i(t) = p_W_Vi(0) + s(t)·u;
//   R_ref_i = R_W_Vi(0).
// Each vehicle gets the wrench (in W, about its origin V) that holds it on its reference:
//   F = F_ff + K_p·(p_ref − p) + K_d·(v_ref − v),   T = r_V_EE × F_obj + K_R·e_R − K_ω·ω,
// allocated to its thrusters by the shared allocator (τ_V = H·S). The feed-forward F_ff is the
// reference motion's own need: the vehicle's Bullet mass (dry + added) times a_ref, minus the
// hull's damping at v_ref (eq. 17, relative to the current), plus F_obj, the vehicle's 1/n share
// of the object's mass times a_ref, of its damping at v_ref and of its net weight, applied at the
// gripper (hence the moment r_V_EE × F_obj). e_R is the rotation vector of R_ref·Rᵀ. The arm
// links' drag is left to the PD terms. Joint velocity commands are zero: the formation moves as a
// rigid body, so the stiff joint drives hold their posture and the welds are not fought.
#include <Eigen/Core>

#include <cmath>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/common/thruster_allocation.hpp"
#include "shoal/physics_server/body_model.hpp"
#include "shoal/physics_server/world.hpp"

namespace shoal::test {

struct CarryGains {
  // [rad/s] natural frequency of each vehicle's position loop, on its share of the swarm's
  // Bullet mass; > 0
  double position_bandwidth_radps = 0.5;
  // [1] damping ratio of the position loop; > 0
  double damping_ratio = 1.0;
  // [N·m/rad] attitude stiffness K_R; >= 0
  double attitude_stiffness_nm_per_rad = 300.0;
  // [N·m·s/rad] attitude damping K_ω; >= 0
  double attitude_damping_nms_per_rad = 300.0;
  // [s] time T in which the reference reaches track.speed_mps; > 0
  double ramp_s = 20.0;
};

class CarryController {
 public:
  // The reference starts from the world's vehicle poses now (t = world.time_s() counts from 0).
  // `speed_mps` overrides track.speed_mps (0 = hover in place).
  CarryController(const Scenario& scenario, const physics::World& world,
                  const CarryGains& gains = {}, double speed_mps = -1.0);

  // [m], [m/s], [m/s²] the reference's along-track distance, speed and acceleration at t [s].
  double along_track_m(double t_s) const;
  double speed_mps(double t_s) const;
  double acceleration_mps2(double t_s) const;
  // [1] the first leg's direction u in W (level).
  const Eigen::Vector3d& track_direction_W() const { return u_W_; }

  // Vehicle i's wrench [F_W; T_W] about V's origin for the world's state now.
  Vector6d wrench_W(const physics::World& world, int vehicle) const;
  // Sets every vehicle's thrust commands (allocated from wrench_W) and zero joint velocities.
  void command(physics::World& world) const;

 private:
  Scenario scenario_;
  CarryGains gains_;
  double speed_mps_;
  Eigen::Vector3d u_W_;
  std::vector<Eigen::Isometry3d> X_W_V0_;
  ThrusterAllocator allocator_;
  physics::BodyDamping hull_damping_;
  physics::BodyDamping object_damping_;
  double vehicle_mass_kg_ = 0.0;  // Bullet mass of hull + arm
  double object_mass_kg_ = 0.0;   // Bullet mass of the object
  double kp_n_per_m_ = 0.0;
  double kd_ns_per_m_ = 0.0;
};

// Runs `world` for `ticks` ticks of run.tick_s: at each tick the controller commands, then the
// world steps tick_s / substep_s substeps; after each tick `after_tick(world)` is called.
template <class AfterTick>
void run_ticks(physics::World& world, const CarryController& controller, const Scenario& scenario,
               int ticks, AfterTick after_tick) {
  const int substeps = static_cast<int>(std::lround(scenario.run.tick_s / scenario.run.substep_s));
  for (int k = 0; k < ticks; ++k) {
    controller.command(world);
    world.step(substeps);
    after_tick(world);
  }
}

}  // namespace shoal::test
