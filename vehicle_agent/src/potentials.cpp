#include "shoal/vehicle/potentials.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace shoal::vehicle {
namespace {

// |d| without the underflow or overflow of squaring: d = (1e-200, 0, 0) keeps |d| = 1e-200.
double length(const Eigen::Vector3d& d) { return std::hypot(d.x(), d.y(), d.z()); }

void require_zone(double value_m, const char* name) {
  if (!std::isfinite(value_m) || value_m <= 0.0) {
    throw std::invalid_argument(std::string(name) + ": the zone radius must be finite and > 0, got " +
                                std::to_string(value_m));
  }
}

void require_gain(double gain, const char* name) {
  if (!std::isfinite(gain) || gain < 0.0) {
    throw std::invalid_argument(std::string(name) + ": the gain must be finite and >= 0, got " +
                                std::to_string(gain));
  }
}

}  // namespace

// ---- QuadraticAttraction ------------------------------------------------------------------

QuadraticAttraction::QuadraticAttraction(double radius_m, double gain, const char* name)
    : radius_m_(radius_m), gain_(gain) {
  require_zone(radius_m, name);
  require_gain(gain, name);
}

Eigen::Vector3d QuadraticAttraction::force(const Eigen::Vector3d& d) const {
  const double r = length(d);
  if (r < radius_m_) return Eigen::Vector3d::Zero();  // the free zone, d = 0 included (r0 > 0)
  const double excess = r - radius_m_;
  return (-gain_ * excess * excess) * (d / r);
}

double QuadraticAttraction::potential(const Eigen::Vector3d& d) const {
  const double r = length(d);
  if (r < radius_m_) return 0.0;
  const double excess = r - radius_m_;
  return gain_ * excess * excess * excess / 3.0;
}

// ---- InverseSquareRepulsion ---------------------------------------------------------------

InverseSquareRepulsion::InverseSquareRepulsion(double cutoff_m, double gain, const char* name)
    : cutoff_m_(cutoff_m), gain_(gain) {
  require_zone(cutoff_m, name);
  require_gain(gain, name);
}

double InverseSquareRepulsion::radial_force(double r) const {
  return gain_ * (1.0 / (r * r) - 1.0 / (cutoff_m_ * cutoff_m_));
}

double InverseSquareRepulsion::radial_potential(double r) const {
  // V(r) = ∫_r^c f(s) ds, so that V(c) = 0 and −dV/dr = f.
  return gain_ * (1.0 / r + r / (cutoff_m_ * cutoff_m_) - 2.0 / cutoff_m_);
}

Eigen::Vector3d InverseSquareRepulsion::force(const Eigen::Vector3d& d) const {
  const double r = length(d);
  if (r >= cutoff_m_) return Eigen::Vector3d::Zero();
  if (r == 0.0) return Eigen::Vector3d::Zero();  // no direction to push along
  // Saturated below kMinRepulsionDistance_m: the magnitude there, along d̂.
  const double f = radial_force(std::max(r, kMinRepulsionDistance_m));
  return f * (d / r);  // d̂ first: f / r alone could overflow for a tiny r
}

double InverseSquareRepulsion::potential(const Eigen::Vector3d& d) const {
  const double r = length(d);
  if (r >= cutoff_m_) return 0.0;
  if (r >= kMinRepulsionDistance_m) return radial_potential(r);
  // Below the floor the force is constant in magnitude, so V continues linearly.
  const double floor_m = kMinRepulsionDistance_m;
  return radial_potential(floor_m) + radial_force(floor_m) * (floor_m - r);
}

// ---- PotentialField -----------------------------------------------------------------------

PotentialField::PotentialField(const PotentialParams& params, double ws_min_m)
    : swarm_(params.R, params.k_s),
      polygon_(params.R, params.k_p),
      collision_(params.d_c, params.k_c),
      workspace_(params.ws_max, params.k_ws),
      arm_collision_(ws_min_m, params.k_ra),
      obstacle_(params.d_o, params.k_o) {}

namespace {

// Every term of vehicle i's field, each on its own distance vector; `evaluate(term, d)` gives
// the term's force or potential. One place says which d goes with which term.
template <class T, class Evaluate>
PotentialTerms<T> evaluate_terms(const PotentialField& field, const PotentialInputs& in,
                                 Evaluate evaluate) {
  PotentialTerms<T> out;
  // eq. 3: d_i = η_i − G_d.
  out.swarm = evaluate(field.swarm(), in.p_W_V - in.p_W_Gd);
  // eqs. 4 and 5: d_ij = η_i − η_j, summed over j ≠ i.
  for (const Eigen::Vector3d& p_W_Vj : in.p_W_peers) {
    const Eigen::Vector3d d_ij = in.p_W_V - p_W_Vj;
    out.polygon += evaluate(field.polygon(), d_ij);
    out.collision += evaluate(field.collision(), d_ij);
  }
  // eqs. 7 and 8 (V_v-o, eq. 6): d = p_B − p_EE, from the arm base to the end-effector
  // (DESIGN.md's sign for eq. 15), the force acting on the vehicle.
  const Eigen::Vector3d d_EE_B = in.p_W_B - in.p_W_EE;
  out.workspace = evaluate(field.workspace(), d_EE_B);
  out.arm_collision = evaluate(field.arm_collision(), d_EE_B);
  // eq. 9: d_io = η_i − p_obs, one term per sensed obstacle point.
  for (const Eigen::Vector3d& p_W_obs : in.p_W_obstacles) {
    out.obstacle += evaluate(field.obstacle(), in.p_W_V - p_W_obs);
  }
  // eqs. 1, 2 and 6: V_i = V_v-v + V_v-o + V_v-e, and the force is the sum of the terms'.
  out.total = out.swarm + out.polygon + out.collision + out.workspace + out.arm_collision +
              out.obstacle;
  return out;
}

}  // namespace

PotentialForces PotentialField::forces(const PotentialInputs& inputs) const {
  return evaluate_terms<Eigen::Vector3d>(
      *this, inputs, [](const auto& term, const Eigen::Vector3d& d) { return term.force(d); });
}

PotentialEnergies PotentialField::energies(const PotentialInputs& inputs) const {
  return evaluate_terms<double>(
      *this, inputs, [](const auto& term, const Eigen::Vector3d& d) { return term.potential(d); });
}

}  // namespace shoal::vehicle
