#include "shoal/comms/channel_process.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/run_recorder.hpp"
#include "shoal/comms/acoustic_channel.hpp"
#include "shoal/comms/comms_csv.hpp"

namespace shoal::comms {
namespace {

using lockstep::TickIndex;

// ---- samples in --------------------------------------------------------------------------

// Node positions at t_k: the ROSV's and every vehicle's body (id = producer id = node id).
std::vector<NodePosition> positions_of(const shoal_msg_GroundTruth& truth, int node_count) {
  std::vector<NodePosition> out;
  for (const shoal_msg_BodyState& body : dds::sequence_view(truth.bodies)) {
    if (body.kind != shoal_msg_BODY_ROSV && body.kind != shoal_msg_BODY_VEHICLE) continue;
    if (body.id >= node_count) continue;  // not a node of this scenario's channel
    out.push_back({body.id, Eigen::Vector3d(body.p_W[0], body.p_W[1], body.p_W[2])});
  }
  return out;
}

// Every frame of the agents' AgentOutput{k−1}, by producer (the barrier's order), each
// sender's frames in the order it sent them.
void append_frames(const shoal_msg_AgentOutput& output, std::vector<ModemFrame>& frames) {
  for (const shoal_msg_ModemFrame& f : dds::sequence_view(output.frames)) {
    const auto payload = dds::sequence_view(f.payload);
    frames.push_back({.src = f.src, .dst = f.dst, .seq = f.seq, .payload = {payload.begin(), payload.end()}});
  }
}

// A FaultCommand sample in the core's terms: producer ids become node names, so a node the
// scenario does not have is refused by the core with a FaultEvent that says so.
std::optional<FaultCommand> to_core(const shoal_msg_FaultCommand& sample) {
  FaultCommand command;
  command.fault_id = sample.fault_id;
  command.origin = sample.origin;
  if (sample.kind == shoal_msg_FAULT_CLEAR) {
    command.action = FaultCommand::Action::kClear;
    return command;
  }
  Fault& fault = command.fault;
  fault.at_s = sample.start_t < 0.0 ? 0.0 : sample.start_t;  // before the current tick = at once
  if (sample.duration_s >= 0.0) fault.duration_s = sample.duration_s;
  fault.both_ways = sample.both_ways;
  // BROADCAST as src: every link (set_loss and set_latency only; the others refuse it).
  const auto link = [&] {
    if (sample.src == shoal_msg_BROADCAST) return;
    fault.src = node_name(sample.src);
    fault.dst = node_name(sample.dst);
  };
  switch (sample.kind) {
    case shoal_msg_FAULT_CUT_LINK:
      fault.kind = FaultKind::kCutLink;
      fault.src = node_name(sample.src);
      fault.dst = node_name(sample.dst);
      break;
    case shoal_msg_FAULT_SILENCE_NODE:
      fault.kind = FaultKind::kSilenceNode;
      fault.node = node_name(sample.src);
      break;
    case shoal_msg_FAULT_OVERRIDE_LOSS:
      fault.kind = FaultKind::kSetLoss;
      fault.loss = sample.value;
      link();
      break;
    case shoal_msg_FAULT_OVERRIDE_LATENCY:
      fault.kind = FaultKind::kSetLatency;
      fault.extra_latency_s = sample.value;
      link();
      break;
    case shoal_msg_FAULT_PARTITION: {
      fault.kind = FaultKind::kPartition;
      std::map<unsigned, std::vector<std::string>> groups;  // groups[i] = group of node i
      const auto group_of = dds::sequence_view(sample.groups);
      for (std::size_t node = 0; node < group_of.size(); ++node) {
        groups[group_of[node]].push_back(node_name(static_cast<NodeId>(node)));
      }
      for (auto& [group, names] : groups) fault.groups.push_back(std::move(names));
      break;
    }
    default:
      return std::nullopt;
  }
  return command;
}

// ---- samples out -------------------------------------------------------------------------

shoal_msg_FaultKind to_idl(FaultKind kind) {
  switch (kind) {
    case FaultKind::kCutLink: return shoal_msg_FAULT_CUT_LINK;
    case FaultKind::kSilenceNode: return shoal_msg_FAULT_SILENCE_NODE;
    case FaultKind::kSetLoss: return shoal_msg_FAULT_OVERRIDE_LOSS;
    case FaultKind::kSetLatency: return shoal_msg_FAULT_OVERRIDE_LATENCY;
    case FaultKind::kPartition: return shoal_msg_FAULT_PARTITION;
  }
  return shoal_msg_FAULT_CUT_LINK;
}

// One ModemDeliveries{dst, k}; the sample points into `deliveries`, which must outlive the write.
void write_deliveries(const dds::Writer<shoal_msg_ModemDeliveries>& writer, TickIndex k,
                      const ReceiverDeliveries& deliveries) {
  if (deliveries.deliveries.size() > shoal_msg_MAX_DELIVERIES) {
    throw std::invalid_argument("ModemDeliveries for " + node_name(deliveries.dst) + " at tick " +
                                std::to_string(k) + ": " + std::to_string(deliveries.deliveries.size()) +
                                " frames due, more than MAX_DELIVERIES = " +
                                std::to_string(shoal_msg_MAX_DELIVERIES));
  }
  std::vector<shoal_msg_Delivery> out(deliveries.deliveries.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Delivery& d = deliveries.deliveries[i];
    out[i].frame.src = d.frame.src;
    out[i].frame.dst = d.frame.dst;
    out[i].frame.seq = d.frame.seq;
    dds::point_sequence(out[i].frame.payload, std::span<const std::uint8_t>(d.frame.payload));
    out[i].t_tx = d.t_tx_s;
    out[i].t_rx = d.t_rx_s;
  }
  shoal_msg_ModemDeliveries sample{};
  sample.dst = deliveries.dst;
  sample.k = k;
  dds::point_sequence(sample.deliveries, std::span<shoal_msg_Delivery>(out));
  writer.write(sample);
}

void write_fault_event(const dds::Writer<shoal_msg_FaultEvent>& writer, const FaultEventRecord& event) {
  shoal_msg_FaultEvent sample{};
  sample.fault_id = static_cast<std::uint32_t>(event.fault_id);
  sample.k = event.k;
  sample.t = event.t_s;
  sample.kind = to_idl(event.kind);
  sample.active = event.active;
  dds::set_string(sample.description, event.description);
  writer.write(sample);
  const auto level = event.refused ? spdlog::level::warn : spdlog::level::info;
  spdlog::log(level, "tick {}: fault {} {}", event.k, event.fault_id, event.description);
}

}  // namespace

int run_channel_process(const Scenario& scenario, const ProcessOptions& options) {
  if (scenario.run.mode == RunMode::kRealtime) {
    // TODO(issue 5, Realtime): publish each delivery once wall time >= epoch + t_rx.
    throw std::invalid_argument("shoal-comms: run.mode realtime is not implemented yet (lockstep only)");
  }
  const auto node_count = static_cast<std::uint32_t>(scenario.vehicles.count) + 1;
  const auto watchdog = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(options.watchdog_s));

  dds::Participant participant(options.domain_id);
  dds::Topic<shoal_msg_Tick> tick_topic(participant);
  dds::Topic<shoal_msg_GroundTruth> truth_topic(participant);
  dds::Topic<shoal_msg_AgentOutput> output_topic(participant);
  dds::Topic<shoal_msg_ModemDeliveries> deliveries_topic(participant);
  dds::Topic<shoal_msg_FaultCommand> command_topic(participant);
  dds::Topic<shoal_msg_FaultEvent> event_topic(participant);
  const dds::Qos qos = dds::Qos::lockstep();
  dds::Reader<shoal_msg_Tick> ticks(participant, tick_topic, qos);
  dds::Reader<shoal_msg_GroundTruth> truths(participant, truth_topic, qos);
  dds::Reader<shoal_msg_AgentOutput> outputs(participant, output_topic, qos);
  dds::Reader<shoal_msg_FaultCommand> commands(participant, command_topic, qos);
  dds::Writer<shoal_msg_ModemDeliveries> deliveries_writer(participant, deliveries_topic, qos);
  dds::Writer<shoal_msg_FaultEvent> event_writer(participant, event_topic, qos);
  lockstep::ExitMonitor exits(participant);
  lockstep::Barrier<shoal_msg_Tick> tick_barrier(participant, ticks, nullptr, {"Tick", watchdog});
  lockstep::Barrier<shoal_msg_GroundTruth> truth_barrier(participant, truths, nullptr, {"GroundTruth", watchdog});
  lockstep::Barrier<shoal_msg_AgentOutput> output_barrier(participant, outputs, &exits, {"AgentOutput", watchdog});

  // Step 0: physics and every agent (ROSV + vehicles) on the other ends. FaultCommand comes
  // from `shoal fault`, which may appear at any time, so it is not waited for.
  lockstep::StartGate gate(participant, options.name, shoal_msg_NO_PRODUCER, "comms");
  gate.expect(ticks, 1);
  gate.expect(truths, 1);
  gate.expect(outputs, node_count);
  gate.expect(deliveries_writer, node_count);
  gate.announce_ready(watchdog);
  spdlog::info("start gate passed: {} nodes on the {} channel", node_count, to_string(scenario.comms.profile));

  AcousticChannel channel(scenario);
  RunRecorder recorder(options.run_dir);
  CsvTable& comms_csv = recorder.table("comms", comms_csv_columns());
  for (TickIndex k = 0;; ++k) {
    auto tick_result = tick_barrier.wait(k, lockstep::LiveSet{0});
    const shoal_msg_Tick& tick = *tick_result.samples.front();
    const lockstep::LiveSet live(dds::sequence_view(tick.live));
    // Tick 0: nothing can be due yet, so every receiver gets its empty deliveries at once.
    if (k == 0) {
      for (NodeId dst = 0; dst < node_count; ++dst) write_deliveries(deliveries_writer, k, {.dst = dst, .deliveries = {}});
    }

    ChannelInputs inputs;
    auto truth_result = truth_barrier.wait(k, lockstep::LiveSet{0});
    inputs.positions = positions_of(*truth_result.samples.front(), static_cast<int>(node_count));
    if (k > 0) {
      for (const auto& output : output_barrier.wait(k - 1, live).samples) append_frames(*output, inputs.frames);
    }
    for (const auto& sample : commands.take()) {
      if (auto command = to_core(*sample)) {
        inputs.fault_commands.push_back(std::move(*command));
      } else {
        spdlog::warn("tick {}: FaultCommand {} of unknown kind {} ignored", k, sample->fault_id,
                     static_cast<int>(sample->kind));
      }
    }

    const ChannelOutputs out = channel.step(k, inputs);
    if (k > 0) {
      for (const ReceiverDeliveries& deliveries : out.deliveries) write_deliveries(deliveries_writer, k, deliveries);
    }
    for (const FrameRecord& record : out.records) write_comms_row(comms_csv, record);
    for (const FaultEventRecord& event : out.fault_events) write_fault_event(event_writer, event);
    if (!out.fault_events.empty()) recorder.flush();
    recorder.on_time(tick.t);
    if (tick.last) break;
  }
  recorder.flush();
  const ChannelCounters& counters = channel.counters();
  spdlog::info("channel done: {} frames submitted, {} sent, {} delivered of {} decisions; {} duplicate and {} "
               "stale AgentOutput samples refused",
               counters.frames_submitted, counters.frames_sent, counters.count(Fate::kDelivered),
               counters.decisions(), output_barrier.duplicates(), output_barrier.stale());
  return 0;
}

}  // namespace shoal::comms
