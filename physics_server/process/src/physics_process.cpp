#include "shoal/physics_server/physics_process.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <span>
#include <utility>

#include "shoal/common/agent_output_messages.hpp"
#include "shoal/common/ground_truth_messages.hpp"
#include "shoal/common/lockstep_dds.hpp"
#include "shoal/common/sensor_messages.hpp"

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
        qos(dds::Qos::lockstep()),
        tick_writer(participant, tick_topic, qos),
        sensor_writers(participant, sensor_topic, qos, lockstep::producer_ids(1, static_cast<ProducerId>(vehicles))),
        rosv_writer(participant, rosv_topic, qos, lockstep::receiver_partition(0)),
        truth_writer(participant, truth_topic, qos),
        outputs(participant, output_topic, qos),
        events(participant, event_topic, qos),
        exits(participant),
        monitor_topic(participant, dds::kMonitorTopic),
        monitor_writer(participant, monitor_topic, dds::Qos::monitor(), dds::kMonitorPartition) {}

  dds::Participant participant;
  dds::Topic<shoal_msg_Tick> tick_topic;
  dds::Topic<shoal_msg_SensorFrame> sensor_topic;
  dds::Topic<shoal_msg_RosvSensors> rosv_topic;
  dds::Topic<shoal_msg_GroundTruth> truth_topic;
  dds::Topic<shoal_msg_AgentOutput> output_topic;
  dds::Topic<shoal_msg_FaultEvent> event_topic;
  dds::Qos qos;
  dds::Writer<shoal_msg_Tick> tick_writer;
  lockstep::ReceiverWriters<shoal_msg_SensorFrame> sensor_writers;  // vehicle i's in its partition
  dds::Writer<shoal_msg_RosvSensors> rosv_writer;                   // in the ROSV's partition
  dds::Writer<shoal_msg_GroundTruth> truth_writer;
  dds::Reader<shoal_msg_AgentOutput> outputs;
  dds::Reader<shoal_msg_FaultEvent> events;
  lockstep::ExitMonitor exits;
  dds::Topic<shoal_msg_GroundTruth> monitor_topic;  // GroundTruth again, for outside readers
  dds::Writer<shoal_msg_GroundTruth> monitor_writer;
};

// Step 0: Tick goes (in realtime only) to every agent and the channel; SensorFrame to the
// vehicles; RosvSensors to the ROSV; GroundTruth to the channel; AgentOutput comes from every
// agent; FaultEvent from the channel. Returns once every peer's Ready is in.
void pass_start_gate(const PhysicsLinks& links, const Scenario& scenario, const PhysicsProcessOptions& options) {
  const auto vehicles = static_cast<std::uint32_t>(scenario.vehicles.count);
  lockstep::StartGate gate(links.participant, options.name, ProducerId{0}, "physics");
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
}

// Step 1 of tick k: Tick{k, live, last}, then one SensorFrame per vehicle, RosvSensors and
// GroundTruth (the state at t_k).
class TickPublisher {
 public:
  explicit TickPublisher(const PhysicsLinks& links) : links_(links) {}

  // Lockstep: the agents whose AgentOutput{k} carried frames, for GroundTruth{k+1}.
  void note_transmitted(const std::vector<dds::Owned<shoal_msg_AgentOutput>>& outputs) {
    transmitted_.clear();
    for (const auto& output : outputs) {
      if (output->frames._length > 0) transmitted_.push_back(output->id);
    }
  }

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
  void write_state(const TickSnapshot& snapshot) {
    const TickIndex k = snapshot.k;
    const double t_s = snapshot.t_s;
    const GroundTruthSample truth(GroundTruthFrame{.k = k,
                                                   .t_s = t_s,
                                                   .live = snapshot.live.ids(),
                                                   .last = snapshot.last,
                                                   .transmitted = transmitted_,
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
  std::vector<std::uint16_t> transmitted_;
};

// The channel's FaultEvents that have arrived → faults.csv.
void record_fault_events(PhysicsCore& core, const PhysicsLinks& links) {
  for (const auto& event : links.events.take()) {
    core.record_channel_fault(event->k, event->t, fault_kind_name(event->kind), event->fault_id, event->active,
                              event->description);
  }
}

// progress.json once per simulated second and at the last tick.
class ProgressReporter {
 public:
  explicit ProgressReporter(const std::filesystem::path& run_dir)
      : run_dir_(run_dir), started_(std::chrono::steady_clock::now()) {}

  void on_tick(const PhysicsCore& core, TickIndex k, double t_s, bool last) {
    const auto second = static_cast<std::int64_t>(std::floor(t_s));
    if ((second == reported_second_ && !last) || run_dir_.empty()) return;
    reported_second_ = second;
    RunProgress progress;
    progress.k = k;
    progress.t_s = t_s;
    progress.last_k = core.last_tick();
    progress.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    progress.real_time_factor = progress.wall_s > 0 ? t_s / progress.wall_s : 0.0;
    progress.min_clearance_m = core.min_object_clearance_m();
    write_progress(run_dir_, progress);
  }

 private:
  std::filesystem::path run_dir_;
  std::chrono::steady_clock::time_point started_;
  std::int64_t reported_second_ = -1;
};

// ---- lockstep ------------------------------------------------------------------------------

std::uint32_t run_lockstep(PhysicsCore& core, PhysicsLinks& links, const PhysicsProcessOptions& options) {
  lockstep::Barrier<shoal_msg_AgentOutput> barrier(links.participant, links.outputs, &links.exits,
                                                   {"AgentOutput", options.watchdog});
  TickPublisher publisher(links);
  ProgressReporter progress(options.run_dir);
  LiveSet live = core.all_producers();
  std::vector<AgentOutputFrame> reports;
  for (TickIndex k = 0;; ++k) {
    const TickSnapshot& snapshot = core.begin_tick(k, live);
    publisher.write_state(snapshot);
    publisher.write_tick(snapshot, live, 0);
    core.record_pending();  // while the channel and the agents work on tick k

    auto result = barrier.wait(k, live);
    publisher.note_transmitted(result.samples);
    reports.clear();
    for (const auto& sample : result.samples) reports.push_back(to_frame(*sample));
    for (ProducerId dead : result.exited) {
      live.erase(dead);
      core.note_exit_reason(dead, links.exits.describe(dead) + " exited at tick " + std::to_string(k));
      spdlog::warn("tick {}: {} left; live set from tick {} is {}", k, links.exits.describe(dead), k + 1,
                   live.to_string());
    }
    record_fault_events(core, links);
    progress.on_tick(core, k, snapshot.t_s, snapshot.last);
    const bool last = snapshot.last;
    core.finish_tick(k, reports);
    if (last) {
      core.flush();
      spdlog::info("{}: last tick {} done; {} duplicate and {} stale AgentOutput samples refused", options.name, k,
                   barrier.duplicates(), barrier.stale());
      return static_cast<std::uint32_t>(k + 1);
    }
  }
}

// ---- realtime ------------------------------------------------------------------------------

// Realtime: the newest AgentOutput of each producer, applied again in every tick until a newer
// one comes (an agent that skipped a tick, or answered late, keeps its last command).
class NewestOutputs {
 public:
  // Keeps the sample when it is the newest of its producer so far.
  void add(const shoal_msg_AgentOutput& sample) {
    const auto it = newest_.find(sample.id);
    if (it != newest_.end() && it->second.first >= sample.k) return;
    newest_.insert_or_assign(sample.id, std::pair{static_cast<TickIndex>(sample.k), to_frame(sample)});
  }
  // Every live producer has an output of tick k (or later).
  bool complete(TickIndex k, const LiveSet& live) const {
    return std::all_of(live.ids().begin(), live.ids().end(), [&](ProducerId id) {
      const auto it = newest_.find(id);
      return it != newest_.end() && it->second.first >= k;
    });
  }
  // The newest output of every live producer that has sent one, sorted by producer id (a live
  // producer without one is held by the core); counts fresh, reused and missing outputs.
  std::vector<AgentOutputFrame> for_tick(TickIndex k, const LiveSet& live) {
    std::vector<AgentOutputFrame> out;
    for (ProducerId id : live.ids()) {
      const auto it = newest_.find(id);
      if (it == newest_.end()) {
        ++missing_;
        continue;
      }
      ++(it->second.first >= k ? fresh_ : reused_);
      out.push_back(it->second.second);
    }
    return out;
  }
  void forget(ProducerId id) { newest_.erase(id); }

  std::uint64_t fresh() const { return fresh_; }
  std::uint64_t reused() const { return reused_; }
  std::uint64_t missing() const { return missing_; }

 private:
  std::map<ProducerId, std::pair<TickIndex, AgentOutputFrame>> newest_;
  std::uint64_t fresh_ = 0;
  std::uint64_t reused_ = 0;
  std::uint64_t missing_ = 0;
};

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

std::uint32_t run_realtime(PhysicsCore& core, PhysicsLinks& links, const Scenario& scenario,
                           const PhysicsProcessOptions& options) {
  const std::int64_t tick_ns = std::llround(scenario.run.tick_s * 1e9);
  TickPublisher publisher(links);
  ProgressReporter progress(options.run_dir);
  dds::WaitSet waitset(links.participant);
  waitset.attach(links.outputs.condition(), 1);
  for (dds_entity_t c : links.exits.conditions()) waitset.attach(c, 2);
  NewestOutputs outputs;
  StepCost cost;
  lockstep::LatenessLog lateness;

  LiveSet live = core.all_producers();
  const TickSnapshot* snapshot = &core.begin_tick(0, live);
  // The epoch one tick from now: tick 0 is ready, and every process has passed the gate.
  const std::int64_t epoch_ns = lockstep::wall_now_ns() + tick_ns;
  spdlog::info("realtime: wall epoch {} ns (CLOCK_REALTIME), tick 0 at it", epoch_ns);
  for (TickIndex k = 0;; ++k) {
    // Step 1 at wall time epoch + t_k, on an absolute deadline.
    const std::int64_t due_ns = epoch_ns + static_cast<std::int64_t>(k) * tick_ns;
    lockstep::sleep_until_wall_ns(due_ns);
    publisher.write_tick(*snapshot, live, epoch_ns);
    lateness.add(lockstep::wall_now_ns() - due_ns);
    publisher.write_state(*snapshot);
    core.record_pending();

    // Outputs as they come, until every live one of tick k is in or the integration must start.
    const std::int64_t integrate_by_ns = due_ns + tick_ns - cost.reserve_ns(tick_ns);
    for (;;) {
      for (const auto& sample : links.outputs.take()) outputs.add(*sample);
      for (ProducerId dead : links.exits.poll()) {
        if (!live.erase(dead)) continue;
        outputs.forget(dead);
        core.note_exit_reason(dead, links.exits.describe(dead) + " exited at tick " + std::to_string(k));
        spdlog::warn("tick {}: {} left; live set from tick {} is {}", k, links.exits.describe(dead), k + 1,
                     live.to_string());
      }
      if (outputs.complete(k, live)) break;
      const std::int64_t now_ns = lockstep::wall_now_ns();
      if (now_ns >= integrate_by_ns) break;
      waitset.wait(std::chrono::nanoseconds(integrate_by_ns - now_ns));
    }
    record_fault_events(core, links);
    progress.on_tick(core, k, snapshot->t_s, snapshot->last);

    const bool last = snapshot->last;
    const std::int64_t step_started_ns = lockstep::wall_now_ns();
    core.finish_tick(k, outputs.for_tick(k, live));
    if (last) {
      core.flush();
      const lockstep::LatenessSummary jitter = lateness.summary();
      spdlog::info("{}: last tick {} done; control-period jitter (Tick lateness): {}; agent outputs fresh {}, "
                   "reused {}, missing {}",
                   options.name, k, lockstep::to_string(jitter), outputs.fresh(), outputs.reused(), outputs.missing());
      if (!options.run_dir.empty()) {
        lockstep::write_lateness_json(
            options.run_dir / "realtime_jitter.json",
            "control-period jitter: wall time at which Tick{k} went out minus epoch + t_k", jitter,
            {{"tick_s", scenario.run.tick_s},
             {"ticks", static_cast<double>(k + 1)},
             {"outputs_fresh", static_cast<double>(outputs.fresh())},
             {"outputs_reused", static_cast<double>(outputs.reused())},
             {"outputs_missing", static_cast<double>(outputs.missing())}});
      }
      return static_cast<std::uint32_t>(k + 1);
    }
    snapshot = &core.begin_tick(k + 1, live);
    cost.add(lockstep::wall_now_ns() - step_started_ns);
  }
}

}  // namespace

std::vector<std::string> default_peer_names(const Scenario& scenario) {
  std::vector<std::string> names{"comms", std::string(kRosvNode)};
  for (int i = 0; i < scenario.vehicles.count; ++i) names.push_back(vehicle_node(i));
  return names;
}

std::uint32_t run_physics_process(const Scenario& scenario, const PhysicsProcessOptions& options) {
  PhysicsCore core(scenario, options.run_dir);
  PhysicsLinks links(options.domain_id, options.name, static_cast<std::size_t>(scenario.vehicles.count));
  pass_start_gate(links, scenario, options);
  spdlog::info("start gate passed: {} vehicles, ROSV and channel; {} ticks of {} s, substep {} s; {}",
               scenario.vehicles.count, core.last_tick() + 1, scenario.run.tick_s, scenario.run.substep_s,
               to_string(scenario.run.mode));
  return scenario.run.mode == RunMode::kRealtime ? run_realtime(core, links, scenario, options)
                                                 : run_lockstep(core, links, options);
}

}  // namespace shoal::physics
