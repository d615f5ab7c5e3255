#include "shoal/physics_server/physics_process.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <span>
#include <sstream>
#include <utility>

#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/common/agent_output_messages.hpp"
#include "shoal/common/ground_truth_messages.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/runner.hpp"
#include "shoal/common/sensor_messages.hpp"
#include "shoal/physics_server/newest_outputs.hpp"
#include "shoal/physics_server/physics_step.hpp"

namespace shoal::physics {
namespace {

using dds::set_vector3;
using dds::to_vector3;
using lockstep::LiveSet;
using lockstep::ProducerId;
using lockstep::TickIndex;

const char* fault_kind_name(shoal_msg_FaultKind kind) {
  switch (kind) {
    case shoal_msg_FAULT_CUT_LINK: return "cut_link";
    case shoal_msg_FAULT_SILENCE_NODE: return "silence_node";
    case shoal_msg_FAULT_OVERRIDE_LOSS: return "set_loss";
    case shoal_msg_FAULT_OVERRIDE_LATENCY: return "set_latency";
    case shoal_msg_FAULT_PARTITION: return "partition";
    case shoal_msg_FAULT_CLEAR: return "clear";
    case shoal_msg_FAULT_CUT_DOWNLINK: return "cut_downlink";
    case shoal_msg_FAULT_SENSOR: return "sensor";
    case shoal_msg_FAULT_SAMPLE_DROPPED: return "sample_dropped";
  }
  return "unknown";
}

// Every DDS entity of the physics shell (the same in both modes: the QoS must match the
// other processes' whatever the mode).
struct PhysicsLinks {
  PhysicsLinks(std::uint32_t domain_id, const std::string& name, std::size_t vehicles)
      : participant(domain_id, name),
        tick_topic(participant),
        sensor_topic(participant),
        rosv_topic(participant),
        truth_topic(participant),
        output_topic(participant),
        event_topic(participant),
        command_topic(participant),
        qos(dds::Qos::lockstep()),
        writer_qos(dds::Qos::lockstep_writer()),
        tick_writer(participant, tick_topic, writer_qos),
        sensor_writers(participant, sensor_topic, writer_qos,
                       lockstep::producer_ids(1, static_cast<ProducerId>(vehicles))),
        rosv_writer(participant, rosv_topic, writer_qos, lockstep::receiver_partition(0)),
        truth_writer(participant, truth_topic, writer_qos),
        outputs(participant, output_topic, qos, lockstep::kEveryProducerPartition),
        events(participant, event_topic, qos),
        commands(participant, command_topic, qos),
        event_writer(participant, event_topic, writer_qos),
        roster(participant),
        exits(participant, roster, ledger),
        monitor_topic(participant, dds::kMonitorTopic),
        monitor_writer(participant, monitor_topic, dds::Qos::monitor(), dds::kMonitorPartition) {}

  dds::Participant participant;
  dds::Topic<shoal_msg_Tick> tick_topic;
  dds::Topic<shoal_msg_SensorFrame> sensor_topic;
  dds::Topic<shoal_msg_RosvSensors> rosv_topic;
  dds::Topic<shoal_msg_GroundTruth> truth_topic;
  dds::Topic<shoal_msg_AgentOutput> output_topic;
  dds::Topic<shoal_msg_FaultEvent> event_topic;
  dds::Topic<shoal_msg_FaultCommand> command_topic;
  dds::Qos qos;         // the readers'
  dds::Qos writer_qos;  // the writers': no reader can make them wait
  dds::Writer<shoal_msg_Tick> tick_writer;
  lockstep::ReceiverWriters<shoal_msg_SensorFrame> sensor_writers;  // vehicle i's in its partition
  dds::Writer<shoal_msg_RosvSensors> rosv_writer;                   // in the ROSV's partition
  dds::Writer<shoal_msg_GroundTruth> truth_writer;
  dds::Reader<shoal_msg_AgentOutput> outputs;
  dds::Reader<shoal_msg_FaultEvent> events;
  dds::Reader<shoal_msg_FaultCommand> commands;    // sensor faults (`shoal fault … sensor`)
  dds::Writer<shoal_msg_FaultEvent> event_writer;  // their answers
  lockstep::Roster roster;                         // who is who, from the Ready samples
  lockstep::DropLedger ledger;                     // the samples nobody may act on
  lockstep::ExitMonitor exits;
  dds::Topic<shoal_msg_GroundTruth> monitor_topic;  // GroundTruth again, for outside readers
  dds::Writer<shoal_msg_GroundTruth> monitor_writer;
};

// Step 0: Tick goes (in realtime only) to every agent and the channel; SensorFrame to the
// vehicles; RosvSensors to the ROSV; GroundTruth to the channel; AgentOutput comes from every
// agent; FaultEvent from the channel. Returns once every peer's Ready is in, with the readers
// guarded: only the process bound to a producer is heard for it (lockstep_dds/admission.hpp).
void pass_start_gate(lockstep::StartGate& gate, PhysicsLinks& links, const Scenario& scenario,
                     const PhysicsProcessOptions& options) {
  const auto vehicles = static_cast<std::uint32_t>(scenario.vehicles.count);
  // Tick: read in realtime only, by the channel and every agent (AgentLinks).
  if (scenario.run.mode == RunMode::kRealtime) gate.expect(links.tick_writer, vehicles + 2);
  for (const auto& [vehicle, writer] : links.sensor_writers.writers()) gate.expect(writer, 1);
  gate.expect(links.rosv_writer, 1);
  gate.expect(links.truth_writer, 1);
  gate.expect(links.outputs, vehicles + 1);
  gate.expect(links.events, 1);
  gate.announce_ready(options.watchdog);
  std::vector<std::string> names{options.name};
  const std::vector<std::string> peers = options.peers.empty() ? default_peer_names(scenario) : options.peers;
  names.insert(names.end(), peers.begin(), peers.end());
  gate.wait_for(names, options.watchdog);
  links.roster.wait_for_processes(names, options.watchdog);
  lockstep::guard(links.outputs, links.roster, links.ledger);
  lockstep::guard(links.events, links.roster, links.ledger);
  lockstep::guard_commands(links.commands, options.run_dir, links.ledger);
}

// The first dropped sample of each reason since the last call, as faults.csv rows.
void note_drops(PhysicsLinks& links, TickIndex k, double tick_s, std::vector<PhysicsEvent>& events) {
  for (const lockstep::Drop& drop : links.ledger.take_firsts_of_reason()) {
    // A producer id no process holds has no node name either.
    const std::string subject = drop.producer == shoal_msg_NO_PRODUCER ? std::string("-")
                                : drop.reason == lockstep::DropReason::kUnknownProducer
                                    ? "producer " + std::to_string(drop.producer)
                                    : comms::node_name(static_cast<comms::NodeId>(drop.producer));
    events.push_back({.k = k,
                      .t_s = static_cast<double>(k) * tick_s,
                      .kind = std::string("sample_dropped_") + lockstep::to_string(drop.reason),
                      .subject = subject,
                      .description = drop.topic + " for tick " + std::to_string(drop.k) + ": " + drop.detail +
                                     " (the first of its kind; physics' log counts the rest)"});
  }
}

// Step 1 of tick k: Tick{k, live, last}, then one SensorFrame per vehicle, RosvSensors and
// GroundTruth (the state at t_k).
class TickPublisher {
 public:
  explicit TickPublisher(const PhysicsLinks& links) : links_(links) {}

  // wall_epoch_ns: 0 in lockstep.
  void write_tick(const TickSnapshot& snapshot, const LiveSet& live, std::int64_t wall_epoch_ns) const {
    shoal_msg_Tick tick{};
    tick.k = static_cast<std::uint32_t>(snapshot.k);
    tick.t = snapshot.t_s;
    tick.last = snapshot.last;
    tick.wall_epoch_ns = wall_epoch_ns;
    dds::point_sequence(tick.live, std::span<const std::uint16_t>(live.ids()));
    links_.tick_writer.write(tick);
  }

  // GroundTruth first: the channel needs it for ModemDeliveries{k}, which every agent waits
  // for, so the sooner the channel starts the sooner the tick ends. Then the sensors.
  // transmitted: the agents whose AgentOutput{k−1} carried frames (lockstep; empty in realtime).
  void write_state(const TickSnapshot& snapshot, const std::vector<ProducerId>& transmitted) {
    const TickIndex k = snapshot.k;
    const double t_s = snapshot.t_s;
    const GroundTruthSample truth(GroundTruthFrame{.k = k,
                                                   .t_s = t_s,
                                                   .live = snapshot.live.ids(),
                                                   .last = snapshot.last,
                                                   .transmitted = transmitted,
                                                   .bodies = snapshot.bodies});
    links_.truth_writer.write(truth.sample());
    // Sensors only to live agents: a dead agent's reader stays matched until its participant's
    // lease runs out (10 s), and the samples it cannot acknowledge would fill the writer's
    // history until a write blocks.
    for (std::size_t i = 0; i < snapshot.vehicles.size(); ++i) {
      const auto id = static_cast<ProducerId>(i + 1);
      if (!snapshot.live.contains(id)) continue;
      links_.sensor_writers.write(to_sample(id, k, t_s, snapshot.last, snapshot.vehicles[i], obstacle_storage_));
    }
    if (snapshot.live.contains(0)) {
      links_.rosv_writer.write(to_sample(k, t_s, snapshot.last, snapshot.usbl_target, snapshot.rosv));
    }
    // Last, after everything the swarm waits for: the monitoring publication (best-effort,
    // keep-last 1: a frozen outside reader cannot make this write wait).
    links_.monitor_writer.write(truth.sample());
  }

 private:
  const PhysicsLinks& links_;
  std::vector<double> obstacle_storage_;
};

// The FaultEvents that have arrived, for faults.csv: the channel's, and the agents' dropped
// samples (not physics' own sensor ones).
std::vector<ChannelFault> take_channel_faults(const PhysicsLinks& links) {
  std::vector<ChannelFault> faults;
  for (const auto& event : links.events.take()) {
    if (event->kind == shoal_msg_FAULT_SENSOR) continue;
    faults.push_back({.k = event->k,
                      .t_s = event->t,
                      .kind = fault_kind_name(event->kind),
                      .fault_id = event->fault_id,
                      .active = event->active,
                      .description = event->description,
                      .source = event->kind == shoal_msg_FAULT_SAMPLE_DROPPED && event->reporter != shoal_msg_NO_PRODUCER
                                    ? comms::node_name(static_cast<comms::NodeId>(event->reporter))
                                    : std::string("comms")});
  }
  return faults;
}

// The sensor faults commanded since the last tick (the channel ignores these commands); a node
// id or name that is not the swarm's is refused by the core, with an event that says so.
std::vector<SensorFaultCommand> take_sensor_commands(const PhysicsLinks& links) {
  std::vector<SensorFaultCommand> out;
  for (const auto& sample : links.commands.take()) {
    if (sample->kind != shoal_msg_FAULT_SENSOR) continue;
    SensorFaultCommand command;
    command.fault_id = sample->fault_id;
    command.origin = sample->origin;
    Fault& fault = command.fault;
    fault.kind = FaultKind::kSensor;
    fault.node = comms::node_name(static_cast<comms::NodeId>(sample->src));
    if (sample->duration_s >= 0.0) fault.duration_s = sample->duration_s;
    const std::optional<SensorName> sensor = sensor_name(sample->sensor);
    const std::optional<SensorFaultMode> mode = sensor_fault_mode(sample->mode);
    if (!sensor || !mode) {
      spdlog::warn("FaultCommand {}: sensor '{}' or mode '{}' unknown; ignored", sample->fault_id,
                   std::string(sample->sensor), std::string(sample->mode));
      continue;
    }
    fault.sensor = *sensor;
    fault.mode = *mode;
    out.push_back(std::move(command));
  }
  return out;
}

// Physics' answers to sensor fault commands (and its scenario sensor faults), as FaultEvent.
void publish_sensor_events(PhysicsLinks& links, const TickSnapshot& snapshot) {
  for (const SensorFaultEvent& event : snapshot.sensor_events) {
    shoal_msg_FaultEvent sample{};
    sample.fault_id = static_cast<std::uint32_t>(event.fault_id);
    sample.k = static_cast<std::uint32_t>(event.k);
    sample.t = snapshot.t_s;  // every event of a snapshot is of its tick
    sample.kind = shoal_msg_FAULT_SENSOR;
    sample.active = event.active;
    dds::set_string(sample.description, event.description);
    sample.reporter = shoal_msg_NO_PRODUCER;
    links.event_writer.write(sample);
  }
}

// An agent found dead while tick k's outputs were awaited: out of the live set from tick k + 1.
// `how`: "exited" (its ProcessExit), or how else physics found it gone.
AgentExit leave(LiveSet& live, const PhysicsLinks& links, ProducerId dead, TickIndex k,
                const std::string& how = "exited") {
  live.erase(dead);
  spdlog::warn("tick {}: {} {}; live set from tick {} is {}", k, links.exits.describe(dead), how, k + 1,
               live.to_string());
  return {.id = dead, .reason = links.exits.describe(dead) + " " + how + " at tick " + std::to_string(k)};
}

// Lockstep stalls, in wall time (docs/records.md, stalls.csv): a tick whose AgentOutputs took
// longer than the barrier's stall period names who was still missing then, and how long the
// whole wait took. Not one of the deterministic records: it depends on the machine, never on
// what is simulated (a stalled agent is waited for, as DESIGN.md says).
class StallLog {
 public:
  explicit StallLog(const std::filesystem::path& run_dir) : path_(run_dir.empty() ? run_dir : run_dir / "stalls.csv") {}

  void add(TickIndex k, double t_s, const std::vector<ProducerId>& stalled, std::chrono::nanoseconds waited) {
    if (stalled.empty()) return;
    const double waited_s = std::chrono::duration<double>(waited).count();
    for (ProducerId id : stalled) {
      spdlog::warn("tick {}: waited {:.3f} s of wall time for {}'s AgentOutput", k, waited_s,
                   comms::node_name(static_cast<comms::NodeId>(id)));
    }
    if (path_.empty()) return;
    if (!out_.is_open()) {
      out_.open(path_, std::ios::trunc);
      out_ << "k,t,subject,waited_s\n";
    }
    for (ProducerId id : stalled) {
      out_ << k << ',' << t_s << ',' << comms::node_name(static_cast<comms::NodeId>(id)) << ',' << waited_s << '\n';
    }
    out_.flush();
  }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

// What both modes' ports share: the live set, physics' last step, the publisher; step k's
// inputs are what came of tick k − 1 (nothing at k = 0).
class PhysicsPort : public lockstep::Port<PhysicsInputs, PhysicsOutputs> {
 public:
  bool ready(TickIndex) const override { return true; }

  std::optional<lockstep::Received<PhysicsInputs>> receive(TickIndex next) final {
    lockstep::Received<PhysicsInputs> received{.k = next, .last = next == last_step_, .inputs = {}};
    if (next > 0) collect(next - 1, received.inputs);
    received.inputs.sensor_commands = take_sensor_commands(links_);
    received.inputs.live = live_;
    return received;
  }

 protected:
  PhysicsPort(PhysicsLinks& links, LiveSet live, TickIndex last_step)
      : links_(links), live_(std::move(live)), last_step_(last_step), publisher_(links) {}

  // Every live agent's AgentOutput{k} (as the mode has them), the agents found dead meanwhile
  // (out of live_ from now on) and the channel's fault events so far.
  virtual void collect(TickIndex k, PhysicsInputs& inputs) = 0;

  PhysicsLinks& links_;
  LiveSet live_;
  const TickIndex last_step_;
  TickPublisher publisher_;
};

// ---- lockstep ------------------------------------------------------------------------------

// Step 1 goes out as soon as the core has the state; step k + 1's inputs are every live agent's
// AgentOutput{k}, waited for at the barrier (an agent found dead meanwhile leaves the live set).
class LockstepPort final : public PhysicsPort {
 public:
  LockstepPort(PhysicsLinks& links, LiveSet live, TickIndex last_step, double tick_s,
               const PhysicsProcessOptions& options)
      : PhysicsPort(links, std::move(live), last_step),
        options_(options),
        tick_s_(tick_s),
        stalls_(options.run_dir),
        barrier_(links.participant, links.outputs, &links.exits,
                 {.what = "AgentOutput", .watchdog = options.watchdog, .ledger = &links.ledger}) {}

  void send(TickIndex, PhysicsOutputs snapshot) override {
    if (snapshot == nullptr) return;
    publish_sensor_events(links_, *snapshot);
    publisher_.write_state(*snapshot, transmitted_);
    publisher_.write_tick(*snapshot, live_, 0);
  }

  void finish() override {
    spdlog::info("{}: last tick {} done; {} duplicate and {} stale AgentOutput samples refused; dropped: {}",
                 options_.name, last_step_ - 1, barrier_.duplicates(), barrier_.stale(), links_.ledger.summary());
  }

 private:
  void collect(TickIndex k, PhysicsInputs& inputs) override {
    auto result = barrier_.wait(k, live_);
    stalls_.add(k, static_cast<double>(k) * tick_s_, result.stalled, result.waited);
    // The agents whose AgentOutput{k} carried frames, for GroundTruth{k + 1}.
    transmitted_.clear();
    inputs.outputs.reserve(result.samples.size());
    for (const auto& sample : result.samples) {
      if (sample->frames._length > 0) transmitted_.push_back(sample->id);
      inputs.outputs.push_back(to_frame(*sample));
    }
    for (ProducerId dead : result.exited) inputs.exits.push_back(leave(live_, links_, dead, k));
    inputs.channel_faults = take_channel_faults(links_);
    note_drops(links_, k, tick_s_, inputs.events);
  }

  const PhysicsProcessOptions& options_;
  const double tick_s_;
  StallLog stalls_;
  lockstep::Barrier<shoal_msg_AgentOutput> barrier_;
  std::vector<ProducerId> transmitted_;
};

// ---- realtime ------------------------------------------------------------------------------

// How long the step from tick k's outputs to tick k+1's samples takes (finish_tick, then
// begin_tick): a peak that decays slowly, so one slow tick raises the reserve for a while.
class StepCost {
 public:
  void add(std::int64_t ns) { peak_ns_ = std::max(ns, static_cast<std::int64_t>(0.99 * static_cast<double>(peak_ns_))); }
  // [ns] how long before the next tick's wall time the integration must start: twice the
  // peak plus 1 ms, at most half a tick.
  std::int64_t reserve_ns(std::int64_t tick_ns) const { return std::min(2 * peak_ns_ + 1'000'000, tick_ns / 2); }

 private:
  std::int64_t peak_ns_ = 2'000'000;
};

// Step 1 of tick k goes out at wall time epoch + t_k, on an absolute deadline; step k + 1's
// inputs are the AgentOutputs that came until every live one of tick k is in or the integration
// must start, the newest of each producer.
class RealtimePort final : public PhysicsPort {
 public:
  RealtimePort(PhysicsLinks& links, LiveSet live, TickIndex last_step, const Scenario& scenario,
               const PhysicsProcessOptions& options)
      : PhysicsPort(links, std::move(live), last_step),
        options_(options),
        tick_s_(scenario.run.tick_s),
        tick_ns_(std::llround(scenario.run.tick_s * 1e9)),
        on_vehicle_death_(scenario.run.on_vehicle_death),
        on_rosv_death_(scenario.run.on_rosv_death),
        lost_writers_(links.outputs.get()),
        waitset_(links.participant) {
    waitset_.attach(links.outputs.condition(), 1);
    for (dds_entity_t c : links.exits.conditions()) waitset_.attach(c, 2);
  }

  void send(TickIndex k, PhysicsOutputs snapshot) override {
    if (k == 0) {
      // The epoch one tick from now: tick 0 is ready, and every process has passed the gate.
      epoch_ns_ = lockstep::wall_now_ns() + tick_ns_;
      spdlog::info("realtime: wall epoch {} ns (CLOCK_REALTIME), tick 0 at it", epoch_ns_);
    } else {
      cost_.add(lockstep::wall_now_ns() - step_started_ns_);
    }
    if (snapshot == nullptr) return;
    publish_sensor_events(links_, *snapshot);
    lockstep::sleep_until_wall_ns(due_ns(k));
    publisher_.write_tick(*snapshot, live_, epoch_ns_);
    lateness_.add(lockstep::wall_now_ns() - due_ns(k));
    publisher_.write_state(*snapshot, {});
  }

  void finish() override {
    const lockstep::LatenessSummary jitter = lateness_.summary();
    spdlog::info("{}: last tick {} done; control-period jitter (Tick lateness): {}; agent outputs fresh {}, "
                 "late {} (at most {} ticks), reused {}, missing {}; dropped: {}",
                 options_.name, last_step_ - 1, lockstep::to_string(jitter), outputs_.fresh(), outputs_.late(),
                 outputs_.max_lag_ticks(), outputs_.reused(), outputs_.missing(), links_.ledger.summary());
    if (options_.run_dir.empty()) return;
    lockstep::write_lateness_json(options_.run_dir / "realtime_jitter.json",
                                  "control-period jitter: wall time at which Tick{k} went out minus epoch + t_k",
                                  jitter,
                                  {{"tick_s", tick_s_},
                                   {"ticks", static_cast<double>(last_step_)},
                                   {"outputs_fresh", static_cast<double>(outputs_.fresh())},
                                   {"outputs_late", static_cast<double>(outputs_.late())},
                                   {"outputs_max_lag_ticks", static_cast<double>(outputs_.max_lag_ticks())},
                                   {"outputs_reused", static_cast<double>(outputs_.reused())},
                                   {"outputs_missing", static_cast<double>(outputs_.missing())}});
  }

 private:
  void collect(TickIndex k, PhysicsInputs& inputs) override {
    const std::int64_t integrate_by_ns = due_ns(k) + tick_ns_ - cost_.reserve_ns(tick_ns_);
    for (;;) {
      for (const auto& sample : links_.outputs.take()) outputs_.add(static_cast<TickIndex>(sample->k), to_frame(*sample));
      for (ProducerId dead : links_.exits.poll()) {
        if (!live_.contains(dead)) continue;
        outputs_.forget(dead);
        inputs.exits.push_back(leave(live_, links_, dead, k));
      }
      take_lost_writers(k, inputs);
      if (outputs_.complete(k, live_)) break;
      const std::int64_t now_ns = lockstep::wall_now_ns();
      if (now_ns >= integrate_by_ns) break;
      waitset_.wait(std::chrono::nanoseconds(integrate_by_ns - now_ns));
    }
    inputs.channel_faults = take_channel_faults(links_);
    inputs.outputs = outputs_.for_tick(k, live_, tick_s_, k + 1 == last_step_, inputs.events);
    note_drops(links_, k, tick_s_, inputs.events);
    step_started_ns_ = lockstep::wall_now_ns();
  }

  // [ns] the wall time tick k is due at
  std::int64_t due_ns(TickIndex k) const { return epoch_ns_ + static_cast<std::int64_t>(k) * tick_ns_; }

  // An agent whose AgentOutput writer is lost — its process ended without its ProcessExit
  // reaching physics yet, or sits on a host cut off from physics' for the participant lease
  // (issue 16) — is handled as a dead one: it leaves the live set (its vehicle held). Under
  // run.on_vehicle_death / on_rosv_death: end_run physics then ends the run, as the launcher
  // does for a process that died: at the next tick, once this one has recorded the agent_exit.
  void take_lost_writers(TickIndex k, PhysicsInputs& inputs) {
    if (!end_run_.empty()) throw std::runtime_error(end_run_);
    // The agents leave once they have answered the last tick: their writers go then.
    if (k + 1 >= last_step_) return;
    for (const auto& participant : lost_writers_.take()) {
      const lockstep::Roster::Entry* entry = participant ? links_.roster.by_participant(*participant) : nullptr;
      if (entry == nullptr || !live_.contains(entry->producer)) continue;
      const ProducerId lost = entry->producer;
      outputs_.forget(lost);
      inputs.exits.push_back(leave(live_, links_, lost, k, "was lost (its writers left, or its DDS lease ran out)"));
      const bool rosv = lost == 0;
      if ((rosv ? on_rosv_death_ : on_vehicle_death_) == DeathPolicy::kEndRun && end_run_.empty()) {
        end_run_ = links_.exits.describe(lost) + " was lost and " + (rosv ? "run.on_rosv_death" : "run.on_vehicle_death") +
                   " is end_run: physics ends the run";
      }
    }
  }



  const PhysicsProcessOptions& options_;
  double tick_s_;
  std::int64_t tick_ns_;
  DeathPolicy on_vehicle_death_, on_rosv_death_;
  std::string end_run_;  // why the run ends at the next tick ("": it goes on)
  dds::LostWriters lost_writers_;
  dds::WaitSet waitset_;
  NewestOutputs outputs_;
  StepCost cost_;
  lockstep::LatenessLog lateness_;
  std::int64_t epoch_ns_ = 0;
  std::int64_t step_started_ns_ = 0;
};

}  // namespace

std::vector<std::string> default_peer_names(const Scenario& scenario) {
  std::vector<std::string> names{"comms", std::string(kRosvNode)};
  for (int i = 0; i < scenario.vehicles.count; ++i) names.push_back(vehicle_node(i));
  return names;
}

std::uint32_t run_physics_process(const Scenario& scenario, const PhysicsProcessOptions& options) {
  PhysicsCore core(scenario, options.run_dir);
  PhysicsLinks links(options.domain_id, options.name, static_cast<std::size_t>(scenario.vehicles.count));
  // The gate, and with it physics' Ready writer, lives as long as the run (start_gate.hpp): a
  // peer slower than physics to take that Ready must still find its writer.
  lockstep::StartGate gate(links.participant, options.name, shoal_msg_NO_PRODUCER, "physics");
  pass_start_gate(gate, links, scenario, options);
  // progress.json's wall clock starts with tick 0, after the gate (docs/records.md).
  ProgressReporter progress(options.run_dir, nullptr);
  PhysicsStep step(core, progress);
  spdlog::info("start gate passed: {} vehicles, ROSV and channel; {} ticks of {} s, substep {} s; {}",
               scenario.vehicles.count, core.last_tick() + 1, scenario.run.tick_s, scenario.run.substep_s,
               to_string(scenario.run.mode));
  if (scenario.run.mode == RunMode::kRealtime) {
    RealtimePort port(links, core.all_producers(), step.last_step(), scenario, options);
    lockstep::Runner<PhysicsStep>(options.name, step, port).run();
  } else {
    LockstepPort port(links, core.all_producers(), step.last_step(), scenario.run.tick_s, options);
    lockstep::Runner<PhysicsStep>(options.name, step, port).run();
  }
  return static_cast<std::uint32_t>(core.last_tick() + 1);
}

}  // namespace shoal::physics
