#pragma once
// The acoustic channel between the ROSV and every vehicle (DESIGN.md, "Acoustic channel" and
// "Time and the lockstep protocol"): who hears what, when, or not at all. A pure core
// (lockstep::StepCore): no DDS and no clock of its own; the process shell and the in-process
// engine feed it one tick at a time.
//
// Tick k (t_k = k·run.tick_s) takes the node positions at t_k (GroundTruth{k}), every frame of
// the live agents' AgentOutput{k−1}, which the modems get at t_k, and the fault commands that
// came in. It returns, for every node, the frames whose delivery time is <= t_k, and one
// record per (frame, receiver) whose fate was settled. A frame handed over at t_k can arrive
// at tick k at the earliest (with `ideal`: a frame an agent sent in tick k−1 arrives at k);
// never in the agent's own tick, and never twice.
//
// The model, one frame at a time:
//  - Transmit queue. Each node's modem sends one frame after another. A frame starts when the
//    modem is free (t_tx = max(t_k, end of the previous frame)); at most
//    comms.tx_queue_messages frames wait behind the one on air, and a frame that finds the
//    queue full is dropped (queue_overflow). So a node never sends faster than its bitrate.
//  - Air time air_time_s(modem, bytes): whole-frame padding on fixed-frame modems.
//  - Per receiver (every other node: frames are broadcasts, dst is addressing only), with
//    the range at t_tx (positions of the tick whose interval [t_k, t_{k+1}) contains t_tx):
//      fault         an active fault cuts the link (cut_link, partition, silence_node)
//      out_of_range  range > comms.range_limit_m
//      half_duplex   the receiver was itself on air while the frame arrived
//      collision     another node's frame overlapped it in time at the receiver (both lost)
//      random_loss   the loss model (Gilbert–Elliott or SNR), then Bernoulli comms.loss
//      delivered     at t_rx = t_tx + air time + range / c + extra latency
//    in that order of precedence. The frame occupies the receiver over
//    [t_tx + range/c, t_tx + range/c + air time); the extra latency (comms.extra_latency_s, a
//    link override or a set_latency fault) delays the hand-over after that, not the sound.
//    Frames that are cut or out of range do not interfere at that receiver; lost or
//    colliding ones do.
//  - `ideal`: no air time, no propagation delay, no range limit and no loss model — but the
//    scenario's loss and latency, link overrides and faults still apply.
//  - A silenced node's frames never go on air (fault at every receiver) and it hears nothing.
//
// Random losses draw from one stream per directed link, (seed, "comms", "loss/<src>-><dst>"),
// created once; the Gilbert–Elliott chain of a link steps once per frame that reaches it.
// Receivers, frames and links are processed in sorted order, so the same inputs give the
// same outputs, bit for bit.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shoal/common/acoustic/modem_frame.hpp"
#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/common/acoustic/random_stream.hpp"
#include "shoal/common/ground_truth.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/comms/faults.hpp"
#include "shoal/comms/loss_models.hpp"

namespace shoal::comms {

// [m] a node's position in W at t_k, from GroundTruth{k}.
struct NodePosition {
  NodeId node = 0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

// The node positions in a tick's true bodies: the ROSV's and every vehicle's (body id = node
// id), ids of node_count and beyond left out. ahead_s > 0 (realtime, which steps the channel
// before GroundTruth{k} exists) moves each on by its velocity over ahead_s.
std::vector<NodePosition> node_positions(std::span<const BodyTruth> bodies, int node_count, double ahead_s = 0.0);

struct ChannelInputs {
  // every node's position at t_k (one per node, any order)
  std::vector<NodePosition> positions;
  // every frame of the live agents' AgentOutput{k−1}; they reach the modems at t_k. Any order
  // across senders; one sender's frames in the order it sent them.
  std::vector<ModemFrame> frames;
  // fault commands received since tick k−1, applied in this order
  std::vector<FaultCommand> fault_commands;
};

// The ModemDeliveries of one receiver at tick k (possibly none).
struct ReceiverDeliveries {
  NodeId dst = 0;
  // by t_rx, then sender, then the order the frames were sent in
  std::vector<Delivery> deliveries;
  bool operator==(const ReceiverDeliveries&) const = default;
};

enum class Fate : std::uint8_t {
  kDelivered,
  kOutOfRange,
  kRandomLoss,
  kCollision,
  kHalfDuplex,
  kQueueOverflow,
  kFault,
};
inline constexpr std::size_t kFateCount = 7;
// comms.csv's names: delivered, out_of_range, random_loss, collision, half_duplex,
// queue_overflow, fault.
std::string_view to_string(Fate fate);

// The fate of one frame at one receiver: one row of comms.csv.
struct FrameRecord {
  // [s] when it went on air (queue_overflow: when the modem refused it)
  double t_tx_s = 0.0;
  // [s] when it was delivered; unset unless fate is kDelivered
  std::optional<double> t_rx_s;
  NodeId src = 0;
  // the receiver (not the frame's addressing)
  NodeId dst = 0;
  std::uint32_t seq = 0;
  // the message's bytes, without padding
  int bytes = 0;
  // [m] range from src to dst at t_tx
  double range_m = 0.0;
  Fate fate = Fate::kDelivered;
  // why, for a frame that was not delivered (empty when delivered); no commas
  std::string cause;
  // the frame's number in this run (every row of one frame has the same), not in comms.csv
  std::uint64_t frame_id = 0;
  bool operator==(const FrameRecord&) const = default;
};

struct ChannelOutputs {
  // one per node, by node id
  std::vector<ReceiverDeliveries> deliveries;
  // the fates settled in this tick, by (t_tx, src, frame, receiver)
  std::vector<FrameRecord> records;
  // faults that took effect or ended at t_k, and refused commands
  std::vector<FaultEventRecord> fault_events;
  bool operator==(const ChannelOutputs&) const = default;
};

// Totals since the start of the run.
struct ChannelCounters {
  // (frame, receiver) fates settled, indexed by Fate
  std::array<std::uint64_t, kFateCount> fates{};
  // frames the agents handed over
  std::uint64_t frames_submitted = 0;
  // frames that went on air
  std::uint64_t frames_sent = 0;
  // (frame, receiver) decisions made: the sum of `fates`
  std::uint64_t decisions() const;
  std::uint64_t count(Fate fate) const { return fates[static_cast<std::size_t>(fate)]; }
};

class AcousticChannel final : public lockstep::StepCore<ChannelInputs, ChannelOutputs> {
 public:
  // @pre scenario has passed load_scenario's checks (validated_scenario for one built in code)
  explicit AcousticChannel(const Scenario& scenario);

  // Tick k; k starts at 0 and goes up by one per call.
  // @throws std::invalid_argument when k is out of order, a node's position is missing, or a
  //   frame has an unknown src or dst or a payload the modem cannot carry (an agent's bug).
  ChannelOutputs step(lockstep::TickIndex k, const ChannelInputs& inputs) override;

  // [s] t_k = k·run.tick_s, the time of tick k everywhere in the channel.
  double tick_time_s(lockstep::TickIndex k) const { return static_cast<double>(k) * tick_s_; }
  // [s] air time of a `bytes` message on this channel's modem (0 with `ideal`).
  double air_time_of(int bytes) const;
  int node_count() const { return static_cast<int>(nodes_.size()); }
  // Frames waiting in node's transmit queue, the one on air excluded, after the last step.
  int queued(NodeId node) const;
  const ChannelCounters& counters() const { return counters_; }
  const FaultSchedule& faults() const { return faults_; }

 private:
  // A frame that has been handed to a modem, with its air time.
  struct Frame {
    std::uint64_t id = 0;
    ModemFrame frame;
    double t_tx_s = 0.0;  // queued: when it will go on air
    double air_s = 0.0;
  };
  // One node's own time on air: the receiver side of half-duplex.
  struct OnAir {
    double start_s = 0.0;
    double end_s = 0.0;
    std::uint32_t seq = 0;
  };
  // A frame in the water at one receiver whose fate is not settled yet (or that may still
  // interfere with one that is not).
  struct Reception {
    std::shared_ptr<const Frame> frame;
    double arrive_s = 0.0;  // [s] first sound at the receiver
    double end_s = 0.0;     // [s] last sound
    double t_rx_s = 0.0;    // [s] hand-over to the receiver if delivered
    double range_m = 0.0;
    double loss = 0.0;  // Bernoulli loss of the link when it went on air
    bool settled = false;
  };
  struct Node {
    Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // at the current tick
    std::deque<Frame> queue;                        // handed over, not yet on air
    double busy_until_s = 0.0;                      // end of the last frame queued or on air
    std::vector<OnAir> on_air;
    std::vector<Reception> receptions;
  };
  // The random losses of one directed link.
  struct Link {
    RandomStream stream;
    std::optional<GilbertElliottChain> chain;
  };

  void read_positions(lockstep::TickIndex k, const ChannelInputs& inputs);
  void check_frame(const ModemFrame& frame) const;
  void submit(double t_k, const ModemFrame& frame, std::vector<FrameRecord>& records);
  void launch(const std::shared_ptr<const Frame>& frame, std::vector<FrameRecord>& records);
  void settle(NodeId receiver, double t_k, ChannelOutputs& out);
  // The fate of reception `index` at `receiver` (not yet settled); sets `cause`.
  Fate decide(NodeId receiver, std::size_t index, std::string& cause);
  bool random_loss(NodeId src, NodeId receiver, const Reception& reception, std::string& cause);
  void prune(NodeId node, double horizon_s);
  void record(std::vector<FrameRecord>& records, const Frame& frame, NodeId receiver, double t_tx_s,
              double range_m, Fate fate, std::string cause,
              std::optional<double> t_rx_s = std::nullopt);
  double range_m(NodeId a, NodeId b) const { return (nodes_[a].p_W - nodes_[b].p_W).norm(); }
  Link& link(NodeId src, NodeId dst) { return links_[src * nodes_.size() + dst]; }

  const CommsConfig comms_;
  const double tick_s_;
  const bool ideal_;
  const Modulation modulation_;
  FaultSchedule faults_;
  std::vector<Node> nodes_;
  std::vector<Link> links_;  // node_count² entries, row = src
  std::optional<lockstep::TickIndex> last_k_;
  std::uint64_t next_frame_id_ = 1;
  ChannelCounters counters_;
};

}  // namespace shoal::comms
