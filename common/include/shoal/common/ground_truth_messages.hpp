#pragma once
// The one IDL codec of GroundTruth (common/ground_truth.hpp): physics writes a
// GroundTruthSample (on shoal_GroundTruth and again on the monitoring publication), the
// channel reads with to_frame. Only the types generated from idl/shoal.idl.
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/ground_truth.hpp"

namespace shoal {

// GroundTruth{frame.k}, its sequences pointing into storage this object owns: keep it alive
// until the sample is written.
class GroundTruthSample {
 public:
  explicit GroundTruthSample(const GroundTruthFrame& frame);
  GroundTruthSample(const GroundTruthSample&) = delete;
  GroundTruthSample& operator=(const GroundTruthSample&) = delete;
  const shoal_msg_GroundTruth& sample() const { return sample_; }

 private:
  shoal_msg_GroundTruth sample_{};
  std::vector<lockstep::ProducerId> live_;
  std::vector<lockstep::ProducerId> transmitted_;
  std::vector<shoal_msg_BodyState> bodies_;
};

GroundTruthFrame to_frame(const shoal_msg_GroundTruth& sample);

}  // namespace shoal
