#pragma once
// The potential field of one vehicle (the paper's eqs. 1–9, as DESIGN.md "Reading the paper:
// decisions", Forces, writes them). A pure core: Eigen and the standard library only.
//
// Every term is radial in its own distance vector d, with d̂ = d/|d|: the force is f(|d|)·d̂
// and the potential V(|d|) is f integrated along the radial direction, F = −∇_d V, with the
// constant chosen so that V = 0 outside the term's zone and V is continuous at its boundary.
// (The paper writes F = ∇V; with its signs that only flips V, so V here is the physical
// potential energy: attraction has V ≥ 0 growing outwards, repulsion V ≥ 0 growing inwards.)
//
// Two radial shapes serve all six terms:
//   QuadraticAttraction(r0, k):     F = −k(|d| − r0)² d̂          for |d| ≥ r0, else 0
//                                   V =  k(|d| − r0)³ / 3        for |d| ≥ r0, else 0
//   InverseSquareRepulsion(c, k):   F = +k(1/|d|² − 1/c²) d̂      for |d| < c,  else 0
//                                   V =  k(1/|d| + |d|/c² − 2/c) for |d| < c,  else 0
// Both F and V are continuous at the boundary (F → 0 and V → 0 there).
//
// |d| = 0 and tiny |d|: an attraction's zone starts at r0 > 0, so near d = 0 it is 0. A
// repulsion is evaluated at no less than kMinRepulsionDistance_m: below it the force keeps
// its magnitude at that distance (along d̂) and V continues linearly, so F = −∇V still holds
// and nothing overflows. At d = 0 exactly d̂ does not exist: the force is the zero vector and
// V takes its (finite) limit. So finite inputs give finite results, unless the magnitude
// itself overflows a double (an attraction with k·(|d| − r0)² > 1.8e308, a repulsion with
// k > ~1e290); then the result is not finite (inf or NaN), and eval-potentials refuses it.
//
// Frames and units: every vector is in W (NED), positions in m, forces in N, V in J (N·m).
#include <Eigen/Core>

#include <span>
#include <type_traits>

#include "shoal/common/scenario.hpp"

namespace shoal::vehicle {

// [m] below this a repulsion saturates (see above); far below any physical distance.
inline constexpr double kMinRepulsionDistance_m = 1e-9;

// ---- the two radial shapes ----------------------------------------------------------------

// Attraction towards the origin of d, active beyond the radius r0: F = −k(|d| − r0)² d̂.
class QuadraticAttraction {
 public:
  // radius_m: [m] r0, finite and > 0; gain: [N/m²] k, finite and >= 0.
  // Throws std::invalid_argument naming `name` otherwise.
  QuadraticAttraction(double radius_m, double gain, const char* name);
  // [N] the force for distance vector d [m].
  Eigen::Vector3d force(const Eigen::Vector3d& d) const;
  // [J] the potential for distance vector d [m]; 0 for |d| <= r0.
  double potential(const Eigen::Vector3d& d) const;
  // [m] r0: the term is active for |d| >= r0.
  double zone_start_m() const { return radius_m_; }
  double gain() const { return gain_; }

 private:
  double radius_m_;
  double gain_;
};

// Repulsion away from the origin of d, active inside the cutoff c: F = +k(1/|d|² − 1/c²) d̂.
class InverseSquareRepulsion {
 public:
  // cutoff_m: [m] c, finite and > 0; gain: [N·m²] k, finite and >= 0.
  // Throws std::invalid_argument naming `name` otherwise.
  InverseSquareRepulsion(double cutoff_m, double gain, const char* name);
  // [N] the force for distance vector d [m].
  Eigen::Vector3d force(const Eigen::Vector3d& d) const;
  // [J] the potential for distance vector d [m]; 0 for |d| >= c.
  double potential(const Eigen::Vector3d& d) const;
  // [m] c: the term is active for |d| < c.
  double zone_end_m() const { return cutoff_m_; }
  double gain() const { return gain_; }

 private:
  // The signed radial force f(r) and the potential V(r) for r >= kMinRepulsionDistance_m.
  double radial_force(double r) const;
  double radial_potential(double r) const;

  double cutoff_m_;
  double gain_;
};

// ---- the six terms ------------------------------------------------------------------------
// Each names what its d is; the force acts on the vehicle.

// eq. 3, formation: d = η_i − G_d; −k_s(|d| − R)² d̂ for |d| >= R (pulls the vehicle towards
// the sphere of radius R about G_d). V = k_s(|d| − R)³/3.
class SwarmPotential : public QuadraticAttraction {
 public:
  SwarmPotential(double R_m, double k_s) : QuadraticAttraction(R_m, k_s, "swarm (R, k_s)") {}
};

// eq. 4, shape: d = η_i − η_j, one peer j; +k_p(1/|d|² − 1/(4R²)) d̂ for |d| < 2R.
// V = k_p(1/|d| + |d|/(4R²) − 1/R).
class PolygonPotential : public InverseSquareRepulsion {
 public:
  PolygonPotential(double R_m, double k_p)
      : InverseSquareRepulsion(2.0 * R_m, k_p, "polygon (R, k_p)") {}
};

// eq. 5, vehicle–vehicle collision: d = η_i − η_j, one peer j; +k_c(1/|d|² − 1/d_c²) d̂ for
// |d| < d_c. V = k_c(1/|d| + |d|/d_c² − 2/d_c).
class CollisionPotential : public InverseSquareRepulsion {
 public:
  CollisionPotential(double d_c_m, double k_c)
      : InverseSquareRepulsion(d_c_m, k_c, "collision (d_c, k_c)") {}
};

// eq. 7, workspace: d = p_B − p_EE (arm base minus end-effector); −k_WS(|d| − WS_max)² d̂ for
// |d| >= WS_max (pulls the vehicle back towards its end-effector). V = k_WS(|d| − WS_max)³/3.
// (The paper's "for d < WS_max" is a typo: DESIGN.md.)
class WorkspacePotential : public QuadraticAttraction {
 public:
  WorkspacePotential(double ws_max_m, double k_ws)
      : QuadraticAttraction(ws_max_m, k_ws, "workspace (ws_max, k_ws)") {}
};

// eq. 8, arm collision: d = p_B − p_EE; +k_RA(1/|d|² − 1/WS_min²) d̂ for |d| < WS_min (pushes
// the vehicle away from its end-effector). V = k_RA(1/|d| + |d|/WS_min² − 2/WS_min).
class ArmCollisionPotential : public InverseSquareRepulsion {
 public:
  ArmCollisionPotential(double ws_min_m, double k_ra)
      : InverseSquareRepulsion(ws_min_m, k_ra, "arm collision (ws_min, k_ra)") {}
};

// eq. 9, vehicle–environment: d = η_i − p_obs (from the sensed obstacle point to the vehicle);
// +k_O(1/|d|² − 1/d_O²) d̂ for |d| < d_O. V = k_O(1/|d| + |d|/d_O² − 2/d_O).
class ObstaclePotential : public InverseSquareRepulsion {
 public:
  ObstaclePotential(double d_o_m, double k_o)
      : InverseSquareRepulsion(d_o_m, k_o, "obstacle (d_o, k_o)") {}
};

// ---- the field of one vehicle -------------------------------------------------------------

// What vehicle i knows (or estimates) at one instant, every position in W [m].
struct PotentialInputs {
  Eigen::Vector3d p_W_V = Eigen::Vector3d::Zero();   // η_i, the vehicle itself
  Eigen::Vector3d p_W_Gd = Eigen::Vector3d::Zero();  // G_d, the desired swarm centre
  std::span<const Eigen::Vector3d> p_W_peers;        // η_j for every j ≠ i
  Eigen::Vector3d p_W_B = Eigen::Vector3d::Zero();   // the arm base B
  Eigen::Vector3d p_W_EE = Eigen::Vector3d::Zero();  // the end-effector
  std::span<const Eigen::Vector3d> p_W_obstacles;    // the sensed obstacle points
};

// Each term's value for the vehicle and their sum: forces [N, in W] (PotentialForces) or
// potential energies [J] (PotentialEnergies). polygon, collision and obstacle are already
// summed over the peers / obstacle points.
template <class T>
struct PotentialTerms {
  static T zero() {
    if constexpr (std::is_arithmetic_v<T>) {
      return T{0};
    } else {
      return T::Zero();
    }
  }
  T swarm = zero();
  T polygon = zero();
  T collision = zero();
  T workspace = zero();
  T arm_collision = zero();
  T obstacle = zero();
  T total = zero();
};
using PotentialForces = PotentialTerms<Eigen::Vector3d>;
using PotentialEnergies = PotentialTerms<double>;

// V_i = V_v-v + V_v-o + V_v-e (eqs. 2, 6 and 9) for one vehicle, and F_i = −∇V_i (eq. 1).
class PotentialField {
 public:
  // params: eq. 19 (scenario `potentials`); ws_min_m: [m] WS_min (scenario
  // `vehicles.ws_min_m`). Throws std::invalid_argument for a non-finite value, a radius or
  // cutoff <= 0 or a negative gain (the scenario loader refuses those before they get here).
  PotentialField(const PotentialParams& params, double ws_min_m);

  PotentialForces forces(const PotentialInputs& inputs) const;
  PotentialEnergies energies(const PotentialInputs& inputs) const;

  const SwarmPotential& swarm() const { return swarm_; }
  const PolygonPotential& polygon() const { return polygon_; }
  const CollisionPotential& collision() const { return collision_; }
  const WorkspacePotential& workspace() const { return workspace_; }
  const ArmCollisionPotential& arm_collision() const { return arm_collision_; }
  const ObstaclePotential& obstacle() const { return obstacle_; }

 private:
  SwarmPotential swarm_;
  PolygonPotential polygon_;
  CollisionPotential collision_;
  WorkspacePotential workspace_;
  ArmCollisionPotential arm_collision_;
  ObstaclePotential obstacle_;
};

}  // namespace shoal::vehicle
