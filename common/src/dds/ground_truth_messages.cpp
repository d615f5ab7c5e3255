#include "shoal/common/ground_truth_messages.hpp"

#include <span>

namespace shoal {
namespace {

shoal_msg_BodyKind to_idl(BodyKind kind) {
  switch (kind) {
    case BodyKind::kVehicle: return shoal_msg_BODY_VEHICLE;
    case BodyKind::kRosv: return shoal_msg_BODY_ROSV;
    case BodyKind::kObject: return shoal_msg_BODY_OBJECT;
    case BodyKind::kLink: return shoal_msg_BODY_LINK;
  }
  return shoal_msg_BODY_VEHICLE;
}

BodyKind from_idl(shoal_msg_BodyKind kind) {
  switch (kind) {
    case shoal_msg_BODY_VEHICLE: return BodyKind::kVehicle;
    case shoal_msg_BODY_ROSV: return BodyKind::kRosv;
    case shoal_msg_BODY_OBJECT: return BodyKind::kObject;
    case shoal_msg_BODY_LINK: return BodyKind::kLink;
  }
  return BodyKind::kVehicle;
}

}  // namespace

GroundTruthSample::GroundTruthSample(const GroundTruthFrame& frame)
    : live_(frame.live), transmitted_(frame.transmitted) {
  bodies_.reserve(frame.bodies.size());
  for (const BodyTruth& body : frame.bodies) {
    shoal_msg_BodyState b{};
    b.kind = to_idl(body.kind);
    b.id = body.id;
    dds::set_vector3(b.p_W, body.p_W);
    b.q_W[0] = body.q_W.w();
    b.q_W[1] = body.q_W.x();
    b.q_W[2] = body.q_W.y();
    b.q_W[3] = body.q_W.z();
    dds::set_vector3(b.v_W, body.v_W);
    dds::set_vector3(b.w_W, body.w_W);
    bodies_.push_back(b);
  }
  sample_.k = static_cast<std::uint32_t>(frame.k);
  sample_.t = frame.t_s;
  sample_.last = frame.last;
  dds::point_sequence(sample_.live, std::span<const lockstep::ProducerId>(live_));
  dds::point_sequence(sample_.transmitted, std::span<const lockstep::ProducerId>(transmitted_));
  dds::point_sequence(sample_.bodies, std::span<shoal_msg_BodyState>(bodies_));
}

GroundTruthFrame to_frame(const shoal_msg_GroundTruth& sample) {
  GroundTruthFrame f;
  f.k = sample.k;
  f.t_s = sample.t;
  f.last = sample.last;
  const auto live = dds::sequence_view(sample.live);
  f.live.assign(live.begin(), live.end());
  const auto transmitted = dds::sequence_view(sample.transmitted);
  f.transmitted.assign(transmitted.begin(), transmitted.end());
  for (const shoal_msg_BodyState& b : dds::sequence_view(sample.bodies)) {
    BodyTruth body;
    body.kind = from_idl(b.kind);
    body.id = b.id;
    body.p_W = dds::to_vector3(b.p_W);
    body.q_W = Eigen::Quaterniond(b.q_W[0], b.q_W[1], b.q_W[2], b.q_W[3]);
    body.v_W = dds::to_vector3(b.v_W);
    body.w_W = dds::to_vector3(b.w_W);
    f.bodies.push_back(body);
  }
  return f;
}

}  // namespace shoal
