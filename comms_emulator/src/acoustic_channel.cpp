#include "shoal/comms/acoustic_channel.hpp"

#include <algorithm>
#include <charconv>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "shoal/common/yaml_reader.hpp"

namespace shoal::comms {
namespace {

// `value` with `digits` decimals, for the causes ("snr 3.2 dB").
std::string fixed(double value, int digits) {
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, digits);
  return std::string(buffer, result.ptr);
}

std::string fault_cause(FaultKind kind, std::uint64_t fault_id) {
  return std::string(to_string(kind)) + " (fault " + std::to_string(fault_id) + ")";
}

bool overlap(double a_start, double a_end, double b_start, double b_end) {
  return a_start < b_end && b_start < a_end;
}

}  // namespace

std::string_view to_string(Fate fate) {
  switch (fate) {
    case Fate::kDelivered:
      return "delivered";
    case Fate::kOutOfRange:
      return "out_of_range";
    case Fate::kRandomLoss:
      return "random_loss";
    case Fate::kCollision:
      return "collision";
    case Fate::kHalfDuplex:
      return "half_duplex";
    case Fate::kQueueOverflow:
      return "queue_overflow";
    case Fate::kFault:
      return "fault";
  }
  return "unknown";
}

std::uint64_t ChannelCounters::decisions() const {
  return std::accumulate(fates.begin(), fates.end(), std::uint64_t{0});
}

AcousticChannel::AcousticChannel(const Scenario& scenario)
    : comms_(scenario.comms),
      tick_s_(scenario.run.tick_s),
      ideal_(scenario.comms.profile == ModemProfile::kIdeal),
      modulation_(modulation_of(scenario.comms.profile)),
      faults_(scenario),
      nodes_(static_cast<std::size_t>(scenario.vehicles.count) + 1) {
  const std::size_t n = nodes_.size();
  links_.reserve(n * n);
  for (std::size_t src = 0; src < n; ++src) {
    for (std::size_t dst = 0; dst < n; ++dst) {
      const std::string purpose = "loss/" + node_name(static_cast<NodeId>(src)) + "->" +
                                  node_name(static_cast<NodeId>(dst));
      Link& link = links_.emplace_back(Link{RandomStream(scenario.seed, "comms", purpose), {}});
      if (!ideal_ && comms_.loss_model == LossModel::kGilbertElliott) {
        link.chain.emplace(comms_.gilbert_elliott, link.stream);
      }
    }
  }
}

double AcousticChannel::air_time_of(int bytes) const {
  return ideal_ ? 0.0 : air_time_s(comms_.modem, bytes);
}

int AcousticChannel::queued(NodeId node) const {
  return static_cast<int>(nodes_.at(node).queue.size());
}

ChannelOutputs AcousticChannel::step(lockstep::TickIndex k, const ChannelInputs& inputs) {
  const lockstep::TickIndex expected = last_k_ ? *last_k_ + 1 : 0;
  if (k != expected) {
    throw std::invalid_argument("AcousticChannel::step: tick " + std::to_string(k) +
                                " out of order (expected " + std::to_string(expected) + ")");
  }
  for (const ModemFrame& frame : inputs.frames) check_frame(frame);
  read_positions(k, inputs);
  last_k_ = k;

  const double t_k = tick_time_s(k);
  const double t_next = tick_time_s(k + 1);
  ChannelOutputs out;
  out.fault_events = faults_.advance(k, inputs.fault_commands);

  // Hand the frames to their modems, sender by sender, each sender's in its own order.
  std::vector<std::size_t> order(inputs.frames.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return inputs.frames[a].src < inputs.frames[b].src;
  });
  for (const std::size_t i : order) submit(t_k, inputs.frames[i], out.records);

  // On air: every queued frame that starts in [t_k, t_{k+1}), with this tick's positions.
  for (Node& node : nodes_) {
    while (!node.queue.empty() && node.queue.front().t_tx_s < t_next) {
      const auto frame = std::make_shared<const Frame>(std::move(node.queue.front()));
      node.queue.pop_front();
      launch(frame, out.records);
    }
  }

  // Settle what is due by t_k at every receiver. Every frame that could overlap one due now
  // is on air already: a frame arrives no earlier than it leaves, and frames that leave later
  // leave at or after t_{k+1} > t_k >= t_rx >= its end.
  out.deliveries.resize(nodes_.size());
  for (std::size_t r = 0; r < nodes_.size(); ++r) {
    out.deliveries[r].dst = static_cast<NodeId>(r);
    settle(static_cast<NodeId>(r), t_k, out);
  }
  for (std::size_t r = 0; r < nodes_.size(); ++r) prune(static_cast<NodeId>(r), t_next);

  std::sort(out.records.begin(), out.records.end(), [](const FrameRecord& a, const FrameRecord& b) {
    return std::tie(a.t_tx_s, a.src, a.frame_id, a.dst) <
           std::tie(b.t_tx_s, b.src, b.frame_id, b.dst);
  });
  return out;
}

void AcousticChannel::check_frame(const ModemFrame& frame) const {
  const auto n = nodes_.size();
  if (frame.src >= n) {
    throw std::invalid_argument("AcousticChannel: frame from unknown node " +
                                std::to_string(frame.src));
  }
  if (frame.dst != kBroadcast && frame.dst >= n) {
    throw std::invalid_argument("AcousticChannel: frame from " + node_name(frame.src) +
                                " to unknown node " + std::to_string(frame.dst));
  }
  const auto bytes = frame.payload.size();
  if (bytes == 0 || bytes > static_cast<std::size_t>(comms_.modem.max_message_bytes)) {
    throw std::invalid_argument("AcousticChannel: frame from " + node_name(frame.src) + " seq " +
                                std::to_string(frame.seq) + " has " + std::to_string(bytes) +
                                " bytes; the modem carries 1 to " +
                                std::to_string(comms_.modem.max_message_bytes));
  }
}

void AcousticChannel::read_positions(lockstep::TickIndex k, const ChannelInputs& inputs) {
  std::vector<bool> seen(nodes_.size(), false);
  for (const NodePosition& position : inputs.positions) {
    if (position.node >= nodes_.size() || seen[position.node]) {
      throw std::invalid_argument("AcousticChannel: tick " + std::to_string(k) +
                                  " has an unknown or repeated position for node " +
                                  std::to_string(position.node));
    }
    seen[position.node] = true;
  }
  for (std::size_t n = 0; n < seen.size(); ++n) {
    if (!seen[n]) {
      throw std::invalid_argument("AcousticChannel: tick " + std::to_string(k) +
                                  " has no position for " + node_name(static_cast<NodeId>(n)));
    }
  }
  for (const NodePosition& position : inputs.positions) nodes_[position.node].p_W = position.p_W;
}

void AcousticChannel::submit(double t_k, const ModemFrame& modem_frame,
                             std::vector<FrameRecord>& records) {
  ++counters_.frames_submitted;
  Node& node = nodes_[modem_frame.src];
  Frame frame{next_frame_id_++, modem_frame, t_k,
              air_time_of(static_cast<int>(modem_frame.payload.size()))};

  const auto every_receiver = [&](Fate fate, const std::string& cause) {
    for (std::size_t r = 0; r < nodes_.size(); ++r) {
      if (r == modem_frame.src) continue;
      const auto receiver = static_cast<NodeId>(r);
      record(records, frame, receiver, t_k, range_m(modem_frame.src, receiver), fate, cause);
    }
  };
  if (const std::uint64_t fault = faults_.silenced_by(modem_frame.src); fault != 0) {
    every_receiver(Fate::kFault, fault_cause(FaultKind::kSilenceNode, fault));
    return;
  }
  // Waiting = queued behind the frame on air (a frame that starts at t_k is on air).
  const auto waiting = std::count_if(node.queue.begin(), node.queue.end(),
                                     [&](const Frame& queued) { return queued.t_tx_s > t_k; });
  if (waiting >= comms_.tx_queue_messages) {
    every_receiver(Fate::kQueueOverflow,
                   "queue full (" + std::to_string(comms_.tx_queue_messages) + " waiting)");
    return;
  }
  frame.t_tx_s = std::max(t_k, node.busy_until_s);
  node.busy_until_s = frame.t_tx_s + frame.air_s;
  node.queue.push_back(std::move(frame));
}

void AcousticChannel::launch(const std::shared_ptr<const Frame>& frame,
                             std::vector<FrameRecord>& records) {
  const NodeId src = frame->frame.src;
  const double t_tx = frame->t_tx_s;
  const std::uint64_t silenced = faults_.silenced_by(src);
  if (silenced == 0) {
    ++counters_.frames_sent;
    if (frame->air_s > 0.0)
      nodes_[src].on_air.push_back({t_tx, t_tx + frame->air_s, frame->frame.seq});
  }
  for (std::size_t r = 0; r < nodes_.size(); ++r) {
    if (r == src) continue;
    const auto receiver = static_cast<NodeId>(r);
    const double range = range_m(src, receiver);
    const LinkState& state = faults_.link(src, receiver);
    if (silenced != 0) {
      record(records, *frame, receiver, t_tx, range, Fate::kFault,
             fault_cause(FaultKind::kSilenceNode, silenced));
    } else if (state.cut_by != 0) {
      record(records, *frame, receiver, t_tx, range, Fate::kFault,
             fault_cause(state.cut_kind, state.cut_by));
    } else if (!ideal_ && range > comms_.range_limit_m) {
      record(records, *frame, receiver, t_tx, range, Fate::kOutOfRange,
             "beyond range_limit_m " + format_number(comms_.range_limit_m));
    } else {
      const double arrive_s = t_tx + (ideal_ ? 0.0 : range / comms_.sound_speed_mps);
      const double end_s = arrive_s + frame->air_s;
      nodes_[r].receptions.push_back(Reception{.frame = frame,
                                               .arrive_s = arrive_s,
                                               .end_s = end_s,
                                               .t_rx_s = end_s + state.extra_latency_s,
                                               .range_m = range,
                                               .loss = state.loss});
    }
  }
}

void AcousticChannel::settle(NodeId receiver, double t_k, ChannelOutputs& out) {
  std::vector<Reception>& receptions = nodes_[receiver].receptions;
  std::vector<Delivery>& delivered = out.deliveries[receiver].deliveries;
  for (std::size_t i = 0; i < receptions.size(); ++i) {
    Reception& reception = receptions[i];
    if (reception.settled || reception.t_rx_s > t_k) continue;
    std::string cause;
    const Fate fate = decide(receiver, i, cause);
    reception.settled = true;
    const Frame& frame = *reception.frame;
    if (fate == Fate::kDelivered) {
      record(out.records, frame, receiver, frame.t_tx_s, reception.range_m, fate, {},
             reception.t_rx_s);
      delivered.push_back({frame.frame, frame.t_tx_s, reception.t_rx_s});
    } else {
      record(out.records, frame, receiver, frame.t_tx_s, reception.range_m, fate, std::move(cause));
    }
  }
  // Receptions are in the order the frames went on air; deliveries go by t_rx.
  std::stable_sort(delivered.begin(), delivered.end(), [](const Delivery& a, const Delivery& b) {
    return std::tie(a.t_rx_s, a.frame.src) < std::tie(b.t_rx_s, b.frame.src);
  });
}

Fate AcousticChannel::decide(NodeId receiver, std::size_t index, std::string& cause) {
  const Node& node = nodes_[receiver];
  const Reception& reception = node.receptions[index];
  for (const OnAir& own : node.on_air) {
    if (overlap(own.start_s, own.end_s, reception.arrive_s, reception.end_s)) {
      cause = "receiver on air (its seq " + std::to_string(own.seq) + ")";
      return Fate::kHalfDuplex;
    }
  }
  const NodeId src = reception.frame->frame.src;
  for (std::size_t j = 0; j < node.receptions.size(); ++j) {
    const Reception& other = node.receptions[j];
    if (j == index || other.frame->frame.src == src) continue;
    if (overlap(other.arrive_s, other.end_s, reception.arrive_s, reception.end_s)) {
      cause = "overlaps " + node_name(other.frame->frame.src) + " seq " +
              std::to_string(other.frame->frame.seq);
      return Fate::kCollision;
    }
  }
  return random_loss(src, receiver, reception, cause) ? Fate::kRandomLoss : Fate::kDelivered;
}

bool AcousticChannel::random_loss(NodeId src, NodeId receiver, const Reception& reception,
                                  std::string& cause) {
  Link& l = link(src, receiver);
  if (!ideal_) {
    switch (comms_.loss_model) {
      case LossModel::kBernoulli:
        break;
      case LossModel::kGilbertElliott: {
        const bool bad = l.chain->bad();
        if (l.chain->lose_next(l.stream)) {
          cause = bad ? "gilbert_elliott bad state" : "gilbert_elliott good state";
          return true;
        }
        break;
      }
      case LossModel::kSnr: {
        const int bytes = static_cast<int>(reception.frame->frame.payload.size());
        const double per = snr_packet_error_rate(comms_, modulation_, bytes, reception.range_m);
        if (l.stream.bernoulli(per)) {
          cause = "snr " + fixed(snr_db(comms_.snr, reception.range_m), 1) + " dB (per " +
                  fixed(per, 4) + ")";
          return true;
        }
        break;
      }
    }
  }
  if (l.stream.bernoulli(reception.loss)) {
    cause = "bernoulli p " + format_number(reception.loss);
    return true;
  }
  return false;
}

void AcousticChannel::prune(NodeId node_id, double t_next) {
  // Nothing that ends at or before the horizon can overlap a reception still to settle here:
  // those start at or after the earliest unsettled arrival, or at or after t_{k+1}.
  Node& node = nodes_[node_id];
  double horizon_s = t_next;
  for (const Reception& reception : node.receptions) {
    if (!reception.settled) horizon_s = std::min(horizon_s, reception.arrive_s);
  }
  std::erase_if(node.receptions, [&](const Reception& reception) {
    return reception.settled && reception.end_s <= horizon_s;
  });
  std::erase_if(node.on_air, [&](const OnAir& own) { return own.end_s <= horizon_s; });
}

void AcousticChannel::record(std::vector<FrameRecord>& records, const Frame& frame, NodeId receiver,
                             double t_tx_s, double range_m, Fate fate, std::string cause,
                             std::optional<double> t_rx_s) {
  ++counters_.fates[static_cast<std::size_t>(fate)];
  records.push_back(FrameRecord{.t_tx_s = t_tx_s,
                                .t_rx_s = t_rx_s,
                                .src = frame.frame.src,
                                .dst = receiver,
                                .seq = frame.frame.seq,
                                .bytes = static_cast<int>(frame.frame.payload.size()),
                                .range_m = range_m,
                                .fate = fate,
                                .cause = std::move(cause),
                                .frame_id = frame.id});
}

std::vector<NodePosition> node_positions(std::span<const BodyTruth> bodies, int node_count, double ahead_s) {
  std::vector<NodePosition> out;
  for (const BodyTruth& body : bodies) {
    if (body.kind != BodyKind::kRosv && body.kind != BodyKind::kVehicle) continue;
    if (body.id >= node_count) continue;  // not a node of this scenario's channel
    Eigen::Vector3d p_W = body.p_W;
    if (ahead_s != 0.0) p_W += ahead_s * body.v_W;
    out.push_back({body.id, p_W});
  }
  return out;
}

}  // namespace shoal::comms
