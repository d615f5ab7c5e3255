#include "carry_controller.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "shoal/physics_server/hydrodynamics.hpp"

namespace shoal::test {
namespace {

constexpr double kPi = std::numbers::pi;

physics::BodyDamping damping_of(const HydrodynamicsConfig& hydrodynamics) {
  physics::BodyDamping damping;
  damping.linear = hydrodynamics.linear_damping;
  damping.quadratic = hydrodynamics.quadratic_damping;
  return damping;
}

// [N] the thrust that cancels a body's damping (eq. 17) when it moves at v_W without turning:
// −τ_D(ν_r) in W, ν_r relative to the current in the body's frame C.
Eigen::Vector3d damping_feed_forward_W(const physics::BodyDamping& damping,
                                       const Eigen::Matrix3d& R_W_C, const Eigen::Vector3d& v_W,
                                       const OceanConfig& ocean) {
  const physics::WrenchW tau = physics::damping_wrench(damping, R_W_C, v_W,
                                                       Eigen::Vector3d::Zero(), ocean);
  return -tau.force_W;
}

}  // namespace

CarryController::CarryController(const Scenario& scenario, const physics::World& world,
                                 const CarryGains& gains, double speed_mps)
    : scenario_(scenario),
      gains_(gains),
      speed_mps_(speed_mps < 0.0 ? scenario.track.speed_mps : speed_mps),
      allocator_(scenario.vehicles.thrusters),
      hull_damping_(damping_of(scenario.vehicles.hydrodynamics)),
      object_damping_(damping_of(scenario.object.hydrodynamics)) {
  if (!(gains.position_bandwidth_radps > 0.0) || !(gains.damping_ratio > 0.0) ||
      !(gains.ramp_s > 0.0)) {
    throw std::invalid_argument("CarryController: bandwidth, damping ratio and ramp must be > 0");
  }
  const Eigen::Vector2d leg = scenario.track.waypoints_m[1] - scenario.track.waypoints_m[0];
  u_W_ = Eigen::Vector3d(leg.x(), leg.y(), 0.0).normalized();
  for (int i = 0; i < world.vehicle_count(); ++i) X_W_V0_.push_back(world.X_W_V(i));

  const VehiclesConfig& v = scenario.vehicles;
  vehicle_mass_kg_ = (v.mass_kg + v.arm.link_masses_kg.sum()) * (1.0 + v.hydrodynamics.added_mass_ratio);
  if (world.has_object()) {
    object_mass_kg_ = scenario.object.mass_kg * (1.0 + scenario.object.hydrodynamics.added_mass_ratio);
  }
  // The position loop acts on the vehicle's share of the whole swarm's mass.
  const double share_kg = vehicle_mass_kg_ + object_mass_kg_ / world.vehicle_count();
  const double w = gains.position_bandwidth_radps;
  kp_n_per_m_ = share_kg * w * w;
  kd_ns_per_m_ = 2.0 * gains.damping_ratio * share_kg * w;
}

double CarryController::speed_mps(double t_s) const {
  const double T = gains_.ramp_s;
  if (t_s <= 0.0) return 0.0;
  if (t_s >= T) return speed_mps_;
  return speed_mps_ * 0.5 * (1.0 - std::cos(kPi * t_s / T));
}

double CarryController::along_track_m(double t_s) const {
  const double T = gains_.ramp_s;
  if (t_s <= 0.0) return 0.0;
  if (t_s >= T) return speed_mps_ * (0.5 * T + (t_s - T));
  return speed_mps_ * 0.5 * (t_s - T / kPi * std::sin(kPi * t_s / T));
}

double CarryController::acceleration_mps2(double t_s) const {
  const double T = gains_.ramp_s;
  if (t_s <= 0.0 || t_s >= T) return 0.0;
  return speed_mps_ * 0.5 * kPi / T * std::sin(kPi * t_s / T);
}

Vector6d CarryController::wrench_W(const physics::World& world, int vehicle) const {
  const double t = world.time_s();
  const int n = world.vehicle_count();
  const Eigen::Vector3d v_ref_W = speed_mps(t) * u_W_;
  const Eigen::Vector3d a_ref_W = acceleration_mps2(t) * u_W_;
  const Eigen::Isometry3d& X_W_V0 = X_W_V0_[static_cast<std::size_t>(vehicle)];
  const Eigen::Vector3d p_ref_W = X_W_V0.translation() + along_track_m(t) * u_W_;
  const Eigen::Isometry3d X_W_V = world.X_W_V(vehicle);
  const Eigen::Matrix3d R_W_V = X_W_V.linear();

  // Feed-forward: the vehicle's own inertia and hull damping at V's origin ...
  Eigen::Vector3d F_W = vehicle_mass_kg_ * a_ref_W +
                        damping_feed_forward_W(hull_damping_, R_W_V, v_ref_W, scenario_.ocean);
  Eigen::Vector3d T_W = Eigen::Vector3d::Zero();
  // ... and its share of the object's inertia, damping and net weight, at the gripper.
  if (world.has_object()) {
    const Eigen::Matrix3d R_W_obj = world.X_W_obj().linear();
    const Eigen::Vector3d F_obj_W =
        (object_mass_kg_ * a_ref_W +
         damping_feed_forward_W(object_damping_, R_W_obj, v_ref_W, scenario_.ocean) -
         scenario_.object.net_weight_n * Eigen::Vector3d::UnitZ()) /
        n;
    const Eigen::Vector3d r_W_EE =
        world.link_poses(vehicle)[physics::World::kArmJoints - 1].translation() -
        X_W_V.translation();
    F_W += F_obj_W;
    T_W += r_W_EE.cross(F_obj_W);
  }
  // PD on the pose relative to the moving reference.
  F_W += kp_n_per_m_ * (p_ref_W - X_W_V.translation()) + kd_ns_per_m_ * (v_ref_W - world.v_W_V(vehicle));
  const Eigen::AngleAxisd e_R(X_W_V0.linear() * R_W_V.transpose());
  T_W += gains_.attitude_stiffness_nm_per_rad * e_R.angle() * e_R.axis() -
         gains_.attitude_damping_nms_per_rad * world.w_W_V(vehicle);

  Vector6d wrench;
  wrench << F_W, T_W;
  return wrench;
}

void CarryController::command(physics::World& world) const {
  for (int i = 0; i < world.vehicle_count(); ++i) {
    const Vector6d w_W = wrench_W(world, i);
    const Eigen::Matrix3d R_V_W = world.X_W_V(i).linear().transpose();
    Vector6d tau_V;
    tau_V << R_V_W * w_W.head<3>(), R_V_W * w_W.tail<3>();
    world.set_thrust_commands(i, allocator_.allocate(tau_V).thrusts_n);
    world.set_joint_velocity_commands(i, Vector7d::Zero());
  }
}

}  // namespace shoal::test
