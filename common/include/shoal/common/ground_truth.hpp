#pragma once
// The true state at t_k (idl/shoal.idl: GroundTruth), one plain struct for every side: physics
// produces it, the channel takes its node positions from it (comms::node_positions), and the
// in-process engine hands physics' bodies over as they are; common/ground_truth_messages.hpp is
// its one IDL codec. Agents never see it.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

#include "shoal/common/lockstep.hpp"

namespace shoal {

enum class BodyKind { kVehicle, kRosv, kObject, kLink };

// One body's true state at t_k (idl BodyState).
struct BodyTruth {
  BodyKind kind = BodyKind::kVehicle;
  // producer id for vehicles and the ROSV; 0 for the object; the link index for links
  std::uint16_t id = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();                  // [m]
  Eigen::Quaterniond q_W = Eigen::Quaterniond::Identity();        // R_W_body
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();                  // [m/s]
  Eigen::Vector3d w_W = Eigen::Vector3d::Zero();                  // [rad/s]
};

// GroundTruth{k}. In lockstep the channel reads no Tick: live and last repeat Tick{k}'s, and
// transmitted says whose ModemTransmission{k−1} to wait for.
struct GroundTruthFrame {
  lockstep::TickIndex k = 0;
  double t_s = 0.0;
  std::vector<lockstep::ProducerId> live;
  bool last = false;
  // producers whose AgentOutput{k−1} had frames
  std::vector<lockstep::ProducerId> transmitted;
  std::vector<BodyTruth> bodies;
};

}  // namespace shoal
