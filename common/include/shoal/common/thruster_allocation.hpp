#pragma once
// Thrust allocation τ = H·S (the paper, after eq. 18; Fossen): the layout matrix H of a
// vehicle's thrusters and the allocator that turns a wrench in the vehicle frame V into
// thrusts. One allocator, shared by the physics and the agents (DESIGN.md, "Geometry and
// vehicle defaults").
//
// Rows of H and of a wrench τ_V: surge X, sway Y, heave Z [N], roll K, pitch M, yaw N [N·m],
// forces along and moments about the axes of V (SNAME: x forward, y starboard, z down), the
// moments taken about V's origin. Column j of H is [u_j; p_V_Tj × u_j] for thruster j at p_V_Tj
// pushing along the unit vector u_j.
#include <Eigen/Core>

#include <vector>

#include "shoal/common/scenario.hpp"

namespace shoal {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// H from thruster positions and directions in V (directions are normalised here). Throws
// std::invalid_argument on a zero or non-finite direction or a non-finite position.
Matrix6Xd thruster_matrix(const std::vector<ThrusterConfig>& layout);

// Numerical rank of H: singular values above 1e-6·σ_max (the tolerance the scenario loader
// uses). 6 = full 6-DOF authority; 0 for an empty layout.
int thruster_matrix_rank(const Matrix6Xd& H);
// Whether the layout can produce every wrench (rank H = 6). Throws like thruster_matrix().
bool has_full_authority(const std::vector<ThrusterConfig>& layout);

// What allocate() produced.
struct ThrustAllocation {
  // [N] S, one per thruster (column of H); each |S_j| <= its limit
  Eigen::VectorXd thrusts_n;
  // [1] s in (0, 1]: H·S = s·τ_V (1 = the wrench as asked; 1 also for a zero wrench)
  double scale = 1.0;
  // s < 1: the asked wrench was beyond the thrusters' limits and was scaled down
  bool saturated = false;
};

// Minimum-norm allocation with direction-preserving saturation.
class ThrusterAllocator {
 public:
  // From the scenario's thrusters (layout and max_thrust_n for each of them). Throws
  // std::invalid_argument when H has rank < 6 or the limit is not positive.
  explicit ThrusterAllocator(const ThrustersConfig& thrusters);
  // From H (6×m, m >= 6) and one limit [N] > 0 per column; throws as above.
  ThrusterAllocator(Matrix6Xd H, Eigen::VectorXd max_thrust_n);

  // S = H⁺ τ_V, the smallest thrusts (2-norm) that give τ_V exactly (H⁺ = Hᵀ(H·Hᵀ)⁻¹, H having
  // full row rank). Where some |S_j| would exceed its limit, the whole wrench is scaled by the
  // one factor s = min_j limit_j/|S_j|, so H·S = s·τ_V keeps τ_V's direction (DESIGN.md) and the
  // most loaded thruster runs at its limit. Throws std::invalid_argument on a non-finite wrench.
  ThrustAllocation allocate(const Vector6d& tau_V) const;

  // τ_V = H·S for thrusts S [N].
  Vector6d wrench(const Eigen::VectorXd& thrusts_n) const;

  const Matrix6Xd& layout_matrix() const { return H_; }
  const Eigen::MatrixXd& pseudo_inverse() const { return H_pinv_; }
  const Eigen::VectorXd& max_thrust_n() const { return max_thrust_n_; }
  int thruster_count() const { return static_cast<int>(H_.cols()); }

 private:
  Matrix6Xd H_;
  Eigen::MatrixXd H_pinv_;  // m×6
  Eigen::VectorXd max_thrust_n_;
};

}  // namespace shoal
