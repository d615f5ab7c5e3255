#include "shoal/common/thruster_allocation.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace shoal {
namespace {

constexpr double kRankTolerance = 1e-6;  // relative to σ_max, as the scenario loader

void require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("thruster allocation: " + what);
}

}  // namespace

Matrix6Xd thruster_matrix(const std::vector<ThrusterConfig>& layout) {
  Matrix6Xd H(6, static_cast<Eigen::Index>(layout.size()));
  for (std::size_t j = 0; j < layout.size(); ++j) {
    const Eigen::Vector3d& p_V_T = layout[j].position_m;
    const Eigen::Vector3d& direction = layout[j].direction;
    require(p_V_T.allFinite(), "thruster " + std::to_string(j) + " has a non-finite position");
    require(direction.allFinite() && direction.norm() > 1e-9,
            "thruster " + std::to_string(j) + " has a zero or non-finite direction");
    const Eigen::Vector3d u = direction.normalized();
    // τ = H·S: force along u, moment p × u about V's origin.
    H.col(static_cast<Eigen::Index>(j)) << u, p_V_T.cross(u);
  }
  return H;
}

int thruster_matrix_rank(const Matrix6Xd& H) {
  if (H.cols() == 0) return 0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(H);
  const Eigen::VectorXd& sigma = svd.singularValues();
  int rank = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) {
    rank += sigma[i] > kRankTolerance * sigma[0] ? 1 : 0;
  }
  return rank;
}

bool has_full_authority(const std::vector<ThrusterConfig>& layout) {
  return thruster_matrix_rank(thruster_matrix(layout)) == 6;
}

ThrusterAllocator::ThrusterAllocator(const ThrustersConfig& thrusters)
    : ThrusterAllocator(thruster_matrix(thrusters.layout),
                        Eigen::VectorXd::Constant(
                            static_cast<Eigen::Index>(thrusters.layout.size()),
                            thrusters.max_thrust_n)) {}

ThrusterAllocator::ThrusterAllocator(Matrix6Xd H, Eigen::VectorXd max_thrust_n)
    : H_(std::move(H)), max_thrust_n_(std::move(max_thrust_n)) {
  require(H_.allFinite(), "H is not finite");
  require(max_thrust_n_.size() == H_.cols(), "one thrust limit per thruster is needed (" +
                                                 std::to_string(H_.cols()) + " thrusters, " +
                                                 std::to_string(max_thrust_n_.size()) +
                                                 " limits)");
  require(max_thrust_n_.allFinite() && (max_thrust_n_.array() > 0.0).all(),
          "every thrust limit must be positive");
  const int rank = thruster_matrix_rank(H_);
  require(rank == 6, "the layout has no full 6-DOF authority (" + std::to_string(H_.cols()) +
                         " thrusters, rank of H " + std::to_string(rank) + ")");
  // H = U Σ Vᵀ with full row rank: H⁺ = V Σ⁻¹ Uᵀ = Hᵀ(H·Hᵀ)⁻¹, the minimum-norm right inverse.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(H_, Eigen::ComputeThinU | Eigen::ComputeThinV);
  H_pinv_ = svd.matrixV() * svd.singularValues().cwiseInverse().asDiagonal() *
            svd.matrixU().transpose();
}

ThrustAllocation ThrusterAllocator::allocate(const Vector6d& tau_V) const {
  require(tau_V.allFinite(), "the wrench is not finite");
  ThrustAllocation allocation;
  allocation.thrusts_n = H_pinv_ * tau_V;
  // One factor for the whole wrench: S is linear in τ, so s·S = H⁺(s·τ) and H·(s·S) = s·τ.
  for (Eigen::Index j = 0; j < allocation.thrusts_n.size(); ++j) {
    const double magnitude = std::abs(allocation.thrusts_n[j]);
    if (magnitude > max_thrust_n_[j]) {
      allocation.scale = std::min(allocation.scale, max_thrust_n_[j] / magnitude);
    }
  }
  if (allocation.scale < 1.0) {
    allocation.saturated = true;
    allocation.thrusts_n *= allocation.scale;
    // The most loaded thruster sits at its limit; clip the last rounding of s·S_j.
    allocation.thrusts_n = allocation.thrusts_n.cwiseMax(-max_thrust_n_).cwiseMin(max_thrust_n_);
  }
  return allocation;
}

Vector6d ThrusterAllocator::wrench(const Eigen::VectorXd& thrusts_n) const {
  require(thrusts_n.size() == H_.cols(), "one thrust per thruster is needed");
  return H_ * thrusts_n;
}

}  // namespace shoal
