#pragma once
// Guidance (scenario control.mode: guidance; issue 11, a documented departure from the paper's
// literal force control, docs/scenario.md): the potential force of eqs. 1–9 becomes a reference
// velocity, and a motion controller tracks it with the vehicle's full authority. A pure core:
// Eigen only.
//
// Why a velocity reference with a speed limit (and not a virtual particle with mass and
// damping): a particle carries a state of its own that drifts from the vehicle whenever the
// welded swarm cannot follow it (the four particles would pull apart); a velocity reference is a
// function of the field at the vehicle's estimated position, bounded, and what it asks is always
// reachable. The paper's own reading fits it: the field gives each vehicle's "desired
// trajectory", and "the I-AUV internal control directly orients the vehicle towards the
// attractive target direction".
//
//   horizontal (x_W, y_W): v_ref = v_Gd + c·f_W, |v_ref| <= max_speed_mps (scaled as a whole)
//   vertical (z_W):        v_ref = sat(k_z·(z_ref − depth), max_depth_speed_mps)
//   force in W:            F = K_v·(v_ref − v_W) + K_i·e,   e = ∫(v_ref − v_W) dt
//
// c is control.guidance.speed_per_force_mps_per_n, v_Gd the velocity of G_d that the ROSV
// broadcasts (eq. 14): the field is read in the frame that moves with the desired swarm centre.
// Without it a vehicle inside the swarm sphere (|η − G_d| < R, where the paper keeps it "free")
// would be told to stop, while the ones behind, pulled by eq. 1, are told to catch up: measured on
// the paper scene, the rear vehicles asked 125–200 N of swarm force, the front ones none, and the
// front vehicles fell 1.3 m back along their compliant arms before the obstacle. Depth is held, not guided by the potentials:
// the paper's potentials "work mainly in the y-direction in this task" (its Figure 8), and with
// the vehicles riding above an obstacle at the object's depth the obstacle term points partly
// upward, which in force mode made the swarm climb over the sphere. z_ref is the vehicle's start
// depth relative to G_d. e is the reference's position relative to the DVL odometry, so the
// position feedback never sees the 5 s steps of the USBL fixes; it is bounded by
// integral_limit_m and frozen while the previous tick's wrench was saturated (conditional
// integration), which step() reports.
#include <Eigen/Core>

#include <optional>

#include "shoal/common/scenario.hpp"

namespace shoal::vehicle {

struct GuidanceInputs {
  // [N] the potential force on the vehicle in W (eqs. 1–9)
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();
  // [m/s] G_d's velocity in W, as estimated from the ROSV's broadcast
  Eigen::Vector3d v_W_Gd = Eigen::Vector3d::Zero();
  // [m/s] velocity over ground in W (the DVL's, rotated by the IMU attitude)
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  // [m] measured depth and its reference, positive down
  double depth_m = 0.0;
  double depth_ref_m = 0.0;
  // [s] since the previous step; >= 0 (0 at the first)
  double dt_s = 0.0;
  // [m/s] transport (control.transport): the horizontal reference, given whole (the object-level
  // reference at this vehicle plus c·f of its own terms; the transport controller limits its
  // speed), tracked with no horizontal integral:
  // the transport controller's integral is shared, and a per-vehicle one would wind up against
  // the welded neighbours. z is ignored.
  std::optional<Eigen::Vector3d> v_ref_horizontal_W;
};

struct GuidanceCommand {
  // [m/s] the reference velocity in W
  Eigen::Vector3d v_ref_W = Eigen::Vector3d::Zero();
  // [N] the force asked of the thrusters, in W
  Eigen::Vector3d f_cmd_W = Eigen::Vector3d::Zero();
  // the horizontal reference was cut to max_speed_mps
  bool speed_limited = false;
  // the integral was frozen this step (previous wrench saturated) or held at its bound
  bool integral_held = false;
};

class GuidanceController {
 public:
  explicit GuidanceController(const GuidanceConfig& config);

  // The reference velocity alone (no state).
  Eigen::Vector3d reference_velocity(const Eigen::Vector3d& f_W, const Eigen::Vector3d& v_W_Gd, double depth_error_m,
                                     bool* speed_limited = nullptr) const;
  // One control step. `previous_saturated`: the allocator scaled the previous step's wrench.
  GuidanceCommand step(const GuidanceInputs& in, bool previous_saturated);
  const Eigen::Vector3d& integral_m() const { return integral_m_; }
  const GuidanceConfig& config() const { return config_; }

 private:
  GuidanceConfig config_;
  Eigen::Vector3d integral_m_ = Eigen::Vector3d::Zero();
};

}  // namespace shoal::vehicle
