#pragma once
// What the channel tests share: inline scenarios, frames, and a driver that steps an
// AcousticChannel tick by tick and keeps every output.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "shoal/common/scenario.hpp"
#include "shoal/comms/acoustic_channel.hpp"

namespace shoal::comms::test {

inline constexpr NodeId kRosv = 0;
inline constexpr NodeId kV0 = 1;
inline constexpr NodeId kV1 = 2;
inline constexpr NodeId kV2 = 3;
inline constexpr NodeId kV3 = 4;

// The default swarm (ROSV + 4 vehicles) with `yaml` on top.
inline Scenario scenario(const std::string& yaml) {
  return load_scenario_from_string(yaml, "scenario.yaml");
}

inline ModemFrame frame(NodeId src, std::uint32_t seq, int bytes, NodeId dst = kBroadcast) {
  ModemFrame f{.src = src, .dst = dst, .seq = seq, .payload = {}};
  f.payload.resize(static_cast<std::size_t>(bytes));
  for (int i = 0; i < bytes; ++i)
    f.payload[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(seq + i);
  return f;
}

// Steps a channel and keeps what came out (with keep_history = false only the last tick's
// outputs, for long statistical runs).
class ChannelDriver {
 public:
  explicit ChannelDriver(const Scenario& s, bool keep_history = true)
      : scenario_(s),
        channel_(s),
        positions_(static_cast<std::size_t>(s.vehicles.count) + 1),
        keep_history_(keep_history) {
    // Default: the nodes 10 m apart along north, well within range.
    for (std::size_t n = 0; n < positions_.size(); ++n) {
      positions_[n] = Eigen::Vector3d(10.0 * static_cast<double>(n), 0.0, 10.0);
    }
  }

  void place(NodeId node, const Eigen::Vector3d& p_W) { positions_.at(node) = p_W; }
  const Eigen::Vector3d& position(NodeId node) const { return positions_.at(node); }

  // One tick: these frames reach the modems at t_k. Returns the tick's outputs.
  const ChannelOutputs& tick(std::vector<ModemFrame> frames = {},
                             std::vector<FaultCommand> commands = {}) {
    ChannelInputs in;
    for (std::size_t n = 0; n < positions_.size(); ++n) {
      in.positions.push_back({static_cast<NodeId>(n), positions_[n]});
    }
    in.frames = std::move(frames);
    in.fault_commands = std::move(commands);
    if (!keep_history_) outputs_.clear();
    outputs_.push_back(channel_.step(k_, in));
    if (keep_history_) {
      for (const ModemFrame& f : in.frames) submitted_at_[{f.src, f.seq}] = k_;
      position_history_.push_back(positions_);
      for (const FrameRecord& r : outputs_.back().records) records_.push_back(r);
    }
    ++k_;
    return outputs_.back();
  }
  // Ticks with no frames until tick `k` has been stepped.
  void run_until(lockstep::TickIndex k) {
    while (k_ <= k) tick();
  }

  AcousticChannel& channel() { return channel_; }
  const Scenario& scenario() const { return scenario_; }
  lockstep::TickIndex next_k() const { return k_; }
  const std::vector<ChannelOutputs>& outputs() const { return outputs_; }
  const std::vector<FrameRecord>& records() const { return records_; }
  // The tick whose inputs carried the frame (src, seq).
  lockstep::TickIndex submitted_at(NodeId src, std::uint32_t seq) const {
    return submitted_at_.at({src, seq});
  }
  // Positions the channel was given at tick k.
  const std::vector<Eigen::Vector3d>& positions_at(lockstep::TickIndex k) const {
    return position_history_.at(k);
  }

  // The records of one receiver, or of (src, dst).
  std::vector<FrameRecord> records_to(NodeId dst) const {
    std::vector<FrameRecord> out;
    for (const FrameRecord& r : records_) {
      if (r.dst == dst) out.push_back(r);
    }
    return out;
  }
  std::vector<FrameRecord> records_on(NodeId src, NodeId dst) const {
    std::vector<FrameRecord> out;
    for (const FrameRecord& r : records_) {
      if (r.src == src && r.dst == dst) out.push_back(r);
    }
    return out;
  }
  // The record of frame (src, seq) at dst; fails the test when there is not exactly one.
  FrameRecord record_of(NodeId src, std::uint32_t seq, NodeId dst) const {
    std::vector<FrameRecord> found;
    for (const FrameRecord& r : records_) {
      if (r.src == src && r.seq == seq && r.dst == dst) found.push_back(r);
    }
    EXPECT_EQ(found.size(), 1u) << "records of " << src << " seq " << seq << " at " << dst;
    return found.empty() ? FrameRecord{} : found.front();
  }

 private:
  Scenario scenario_;
  AcousticChannel channel_;
  std::vector<Eigen::Vector3d> positions_;
  bool keep_history_ = true;
  lockstep::TickIndex k_ = 0;
  std::vector<ChannelOutputs> outputs_;
  std::vector<FrameRecord> records_;
  std::map<std::pair<NodeId, std::uint32_t>, lockstep::TickIndex> submitted_at_;
  std::vector<std::vector<Eigen::Vector3d>> position_history_;
};

}  // namespace shoal::comms::test
