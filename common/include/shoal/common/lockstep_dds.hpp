#pragma once
// The lockstep protocol over DDS (DESIGN.md, "Time and the lockstep protocol"): the Ready
// start gate, the exit monitor that turns ProcessExit into a smaller live set, and the
// barrier that waits for the expected (producer, tick) samples. A barrier never substitutes a
// sample on wall time: a stalled but living producer is waited for, and only the long
// watchdog ends the wait, by aborting the run with the names of the missing producers.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/lockstep.hpp"

namespace shoal::lockstep {

// The run made no progress for the watchdog period; the message names who is missing.
class WatchdogExpired : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// (producer, tick) of every lockstep sample type.
inline ProducerId producer_of(const shoal_msg_AgentOutput& s) { return s.id; }
inline ProducerId producer_of(const shoal_msg_SensorFrame& s) { return s.vehicle; }
inline ProducerId producer_of(const shoal_msg_ModemDeliveries& s) { return s.dst; }
inline ProducerId producer_of(const shoal_msg_ModemTransmission& s) { return s.src; }
inline ProducerId producer_of(const shoal_msg_Tick&) { return 0; }
inline ProducerId producer_of(const shoal_msg_RosvSensors&) { return 0; }
inline ProducerId producer_of(const shoal_msg_GroundTruth&) { return 0; }
template <class T>
TickIndex tick_of(const T& s) {
  return s.k;
}

// The DDS partition of the samples meant for one receiver (SensorFrame for vehicle i,
// ModemDeliveries for node i): each receiver subscribes to its own partition only, and
// the writer of receiver i's samples publishes there, so no process is sent (and wakes up
// for) another receiver's samples.
inline std::string receiver_partition(ProducerId receiver) { return "to-" + std::to_string(receiver); }

// Producer ids first, first + 1, …, last (none when last < first).
inline std::vector<ProducerId> producer_ids(ProducerId first, ProducerId last) {
  std::vector<ProducerId> ids;
  for (unsigned id = first; id <= last; ++id) ids.push_back(static_cast<ProducerId>(id));
  return ids;
}

// One writer per receiver, each in that receiver's partition; a sample goes out on the
// writer of its receiver (producer_of: SensorFrame.vehicle, ModemDeliveries.dst).
template <class T>
class ReceiverWriters {
 public:
  ReceiverWriters(const dds::Participant& participant, const dds::Topic<T>& topic, const dds::Qos& qos,
                  const std::vector<ProducerId>& receivers) {
    for (ProducerId r : receivers) writers_.try_emplace(r, participant, topic, qos, receiver_partition(r));
  }
  // @throws std::invalid_argument for a receiver it has no writer for.
  void write(const T& sample) const {
    const auto it = writers_.find(producer_of(sample));
    if (it == writers_.end()) {
      throw std::invalid_argument(std::string(dds::TopicTraits<T>::name) + " for receiver " +
                                  std::to_string(producer_of(sample)) + ", which has no writer");
    }
    it->second.write(sample);
  }
  const std::map<ProducerId, dds::Writer<T>>& writers() const { return writers_; }

 private:
  std::map<ProducerId, dds::Writer<T>> writers_;
};

// Knows every process by the Ready it published, and which of them have exited.
class ExitMonitor {
 public:
  explicit ExitMonitor(const dds::Participant& participant);
  // Reads what has arrived; returns the producer ids that exited since the last call.
  std::vector<ProducerId> poll();
  // Every producer that has exited so far.
  const std::set<ProducerId>& exited() const { return exited_; }
  // "vehicle-2 (producer 2)", or "producer 2" for one that never said Ready.
  std::string describe(ProducerId producer) const;
  std::vector<dds_entity_t> conditions() const { return {exits_.condition(), ready_.condition()}; }

 private:
  dds::Topic<shoal_msg_ProcessExit> exit_topic_;
  dds::Topic<shoal_msg_Ready> ready_topic_;
  dds::Reader<shoal_msg_ProcessExit> exits_;
  dds::Reader<shoal_msg_Ready> ready_;
  std::map<std::string, ProducerId> producers_;
  std::set<std::string> exited_processes_;
  std::set<ProducerId> exited_;
};

struct BarrierOptions {
  std::string what;                              // e.g. "AgentOutput", for messages
  std::chrono::nanoseconds watchdog = std::chrono::seconds(60);
  std::chrono::nanoseconds slice = std::chrono::milliseconds(500);  // how often the watchdog looks
};

// Waits for one sample of tick k from every expected producer that is still alive.
template <class T>
class Barrier {
 public:
  struct Result {
    std::vector<dds::Owned<T>> samples;  // sorted by producer id
    std::vector<ProducerId> exited;      // expected producers found dead while waiting
  };

  Barrier(const dds::Participant& participant, const dds::Reader<T>& reader, ExitMonitor* exits,
          BarrierOptions options)
      : reader_(reader), exits_(exits), options_(std::move(options)), waitset_(participant) {
    waitset_.attach(reader_.condition(), 1);
    if (exits_ != nullptr) {
      for (dds_entity_t c : exits_->conditions()) waitset_.attach(c, 2);
    }
  }

  Result wait(TickIndex k, const LiveSet& expected) {
    Result result;
    LiveSet waiting_for = expected;
    auto last_progress = std::chrono::steady_clock::now();
    size_t have = 0;
    const auto drain = [&] {
      for (auto& sample : reader_.take()) {
        const ProducerId producer = producer_of(*sample);
        const TickIndex tick = tick_of(*sample);
        // A producer this tick does not wait for may still be waited for in a later tick (the
        // senders of ModemTransmission change from tick to tick): only its samples of this tick
        // or earlier are none of this barrier's business.
        if (!expected.contains(producer) && tick <= k) {
          ++foreign_;
          continue;
        }
        const auto admission = collector_.add(producer, tick, std::move(sample));
        if (admission != SampleCollector<dds::Owned<T>>::Admission::accepted) note_refused(admission);
      }
    };
    for (;;) {
      drain();
      if (exits_ != nullptr) {
        // What a producer wrote before it exited is in the reader by the time its exit is seen
        // (its writer lingered until acknowledged; the launcher reports the exit after that), but
        // it may have come in after the take above: take once more when an exit is new, and a
        // producer that answered tick k keeps its answer and leaves the live set from the next
        // tick. Without this an agent's answer to the last tick was lost now and then on a loaded
        // machine (seen by integration.mission_determinism beside CPU hogs).
        if (!exits_->poll().empty()) drain();
        for (ProducerId id : exits_->exited()) {
          if (waiting_for.contains(id) && !collector_.missing(k, LiveSet{id}).empty()) {
            waiting_for.erase(id);
            result.exited.push_back(id);
          }
        }
      }
      const auto missing = collector_.missing(k, waiting_for);
      if (missing.empty()) break;
      if (waiting_for.size() - missing.size() != have) {
        have = waiting_for.size() - missing.size();
        last_progress = std::chrono::steady_clock::now();
      }
      const auto waited = std::chrono::steady_clock::now() - last_progress;
      if (waited >= options_.watchdog) throw WatchdogExpired(watchdog_message(k, missing, waited));
      waitset_.wait(std::min<std::chrono::nanoseconds>(options_.slice, options_.watchdog - waited));
    }
    for (auto& [id, sample] : collector_.take(k, waiting_for)) result.samples.push_back(std::move(sample));
    return result;
  }

  uint64_t duplicates() const { return collector_.duplicates(); }
  uint64_t stale() const { return collector_.stale(); }
  // Samples of producers outside the expected set of their tick (or an earlier one), dropped
  // unread.
  uint64_t foreign() const { return foreign_; }

 private:
  void note_refused(typename SampleCollector<dds::Owned<T>>::Admission admission);
  std::string watchdog_message(TickIndex k, const std::vector<ProducerId>& missing,
                               std::chrono::nanoseconds waited) const;

  const dds::Reader<T>& reader_;
  ExitMonitor* exits_;
  BarrierOptions options_;
  dds::WaitSet waitset_;
  SampleCollector<dds::Owned<T>> collector_;
  uint64_t foreign_ = 0;
};

// Step 0: a process says Ready once its endpoints have matched what the scenario implies;
// physics (the leader) starts tick 0 when every Ready is in.
class StartGate {
 public:
  StartGate(const dds::Participant& participant, std::string process, ProducerId producer, std::string role);

  template <class T>
  void expect(const dds::Writer<T>& writer, uint32_t readers) {
    endpoints_.push_back({dds::TopicTraits<T>::name, writer.get(), true, readers});
  }
  template <class T>
  void expect(const dds::Reader<T>& reader, uint32_t writers) {
    endpoints_.push_back({dds::TopicTraits<T>::name, reader.get(), false, writers});
  }

  // Waits until every expected endpoint has matched, then publishes Ready.
  void announce_ready(std::chrono::nanoseconds timeout);
  // Waits until every named process has published Ready; returns process -> producer id.
  std::map<std::string, ProducerId> wait_for(const std::vector<std::string>& processes,
                                             std::chrono::nanoseconds timeout);

 private:
  struct Endpoint {
    std::string topic;
    dds_entity_t entity;
    bool is_writer;
    uint32_t expected;
  };
  dds_entity_t participant_;
  dds::Topic<shoal_msg_Ready> topic_;
  dds::Writer<shoal_msg_Ready> writer_;
  dds::Reader<shoal_msg_Ready> reader_;
  std::string process_;
  ProducerId producer_;
  std::string role_;
  std::vector<Endpoint> endpoints_;
  std::map<std::string, ProducerId> seen_;
};

// Every DDS entity of an agent's shell (the ROSV's with RosvSensors, a vehicle's with
// SensorFrame): its sensors and its deliveries (both in its receiver partition) in, its
// AgentOutput out; in realtime the clock too (Tick, for its wall epoch), in lockstep its
// ModemTransmission out instead. In lockstep an agent reads no Tick (its sensor sample carries
// `last`) and the channel reads no AgentOutput (only the ModemTransmissions GroundTruth names):
// a reader that is not needed would still be sent every sample.
template <class Sensor>
struct AgentLinks {
  AgentLinks(std::uint32_t domain_id, const std::string& name, ProducerId self, bool realtime)
      : participant(domain_id, name),
        tick_topic(participant),
        sensor_topic(participant),
        delivery_topic(participant),
        output_topic(participant),
        ticks(realtime ? std::optional<dds::Reader<shoal_msg_Tick>>(std::in_place, participant, tick_topic,
                                                                     dds::Qos::lockstep())
                       : std::nullopt),
        sensors(participant, sensor_topic, dds::Qos::lockstep(), receiver_partition(self)),
        deliveries(participant, delivery_topic, dds::Qos::lockstep(), receiver_partition(self)),
        outputs(participant, output_topic, dds::Qos::lockstep()),
        transmission_topic(participant),
        transmissions(realtime ? std::nullopt
                               : std::optional<dds::Writer<shoal_msg_ModemTransmission>>(
                                     std::in_place, participant, transmission_topic, dds::Qos::lockstep())) {}

  // Step 0: what the agent's endpoints must match before it says Ready — one writer of Tick
  // (realtime), of its sensors and of its deliveries; AgentOutput read by physics (and in
  // realtime by the channel), ModemTransmission (lockstep) by the channel.
  void expect(StartGate& gate) const {
    if (ticks) gate.expect(*ticks, 1);
    gate.expect(sensors, 1);
    gate.expect(deliveries, 1);
    gate.expect(outputs, ticks ? 2 : 1);
    if (transmissions) gate.expect(*transmissions, 1);
  }

  // Step 3: tick k's AgentOutput, after its frames as a ModemTransmission when there are any
  // (lockstep), so the channel has them by the time physics names the agent in GroundTruth.
  void write(const shoal_msg_AgentOutput& output) const {
    if (transmissions && output.frames._length > 0) {
      shoal_msg_ModemTransmission transmission{};
      transmission.src = output.id;
      transmission.k = output.k;
      transmission.frames = output.frames;  // points at the output's frames, owns nothing
      transmission.frames._release = false;
      transmissions->write(transmission);
    }
    outputs.write(output);
  }

  dds::Participant participant;
  dds::Topic<shoal_msg_Tick> tick_topic;
  dds::Topic<Sensor> sensor_topic;
  dds::Topic<shoal_msg_ModemDeliveries> delivery_topic;
  dds::Topic<shoal_msg_AgentOutput> output_topic;
  std::optional<dds::Reader<shoal_msg_Tick>> ticks;  // realtime only
  dds::Reader<Sensor> sensors;
  dds::Reader<shoal_msg_ModemDeliveries> deliveries;
  dds::Writer<shoal_msg_AgentOutput> outputs;
  dds::Topic<shoal_msg_ModemTransmission> transmission_topic;
  std::optional<dds::Writer<shoal_msg_ModemTransmission>> transmissions;  // lockstep only
};

// ---- realtime (DESIGN.md, "Modes") ---------------------------------------------------------
// Physics paces to the wall clock and waits for nobody; Tick carries the wall epoch
// (CLOCK_REALTIME of t = 0), so every process on the host turns t_sim into wall time exactly.

// [ns] CLOCK_REALTIME now, the clock of Tick.wall_epoch_ns.
std::int64_t wall_now_ns();
// [ns] the wall time of simulated time t_s for a run whose t = 0 is at epoch_ns.
std::int64_t wall_time_ns(std::int64_t epoch_ns, double t_s);
// Sleeps until CLOCK_REALTIME reaches wall_ns: an absolute deadline, so a loop of deadlines
// does not drift. Returns at once for a deadline in the past.
void sleep_until_wall_ns(std::int64_t wall_ns);

// How late realtime events were (wall time of the event − its due wall time), in ms.
struct LatenessSummary {
  std::size_t count = 0;
  double mean_ms = 0.0;
  double p50_ms = 0.0;
  double p99_ms = 0.0;  // nearest rank
  double max_ms = 0.0;
};

// Collects the lateness of one kind of event over a run.
class LatenessLog {
 public:
  void add(std::int64_t lateness_ns) { lateness_ns_.push_back(lateness_ns); }
  std::size_t size() const { return lateness_ns_.size(); }
  LatenessSummary summary() const;

 private:
  std::vector<std::int64_t> lateness_ns_;
};

// "mean 0.08 ms, p50 0.06 ms, p99 0.41 ms, max 1.20 ms over 1001"
std::string to_string(const LatenessSummary& summary);
// Writes {"what", "count", "mean_ms", "p50_ms", "p99_ms", "max_ms"} plus `extra` to file
// (atomically, so a reader never sees half of it).
void write_lateness_json(const std::filesystem::path& file, const std::string& what, const LatenessSummary& summary,
                         const std::map<std::string, double>& extra = {});

// Realtime: every sample of `producer` that has arrived, in arrival order, without waiting
// (possibly none); samples of other producers are dropped.
template <class T>
std::vector<dds::Owned<T>> take_of(const dds::Reader<T>& reader, ProducerId producer) {
  std::vector<dds::Owned<T>> out;
  for (auto& sample : reader.take()) {
    if (producer_of(*sample) == producer) out.push_back(std::move(sample));
  }
  return out;
}

// An agent's side of realtime: hands out the newest tick whose Tick and sensor sample (of
// sensor_producer) are both in, never one older than the last handed out. Ticks that were
// overtaken before the agent got to them are skipped and counted; nothing blocks on the
// channel.
template <class Sensor>
class RealtimeFollower {
 public:
  struct Step {
    TickIndex k = 0;
    bool last = false;
    dds::Owned<Sensor> sensors;
    std::int64_t wall_epoch_ns = 0;
    TickIndex skipped = 0;  // ticks passed over just before this one
  };

  RealtimeFollower(const dds::Participant& participant, const dds::Reader<shoal_msg_Tick>& ticks,
                   const dds::Reader<Sensor>& sensors, ProducerId sensor_producer, std::chrono::nanoseconds watchdog)
      : ticks_(ticks), sensors_(sensors), producer_(sensor_producer), watchdog_(watchdog), waitset_(participant) {
    waitset_.attach(ticks_.condition(), 1);
    waitset_.attach(sensors_.condition(), 2);
  }

  // Blocks until a newer tick is complete. @throws WatchdogExpired after `watchdog` without one.
  Step next() {
    const auto started = std::chrono::steady_clock::now();
    for (;;) {
      for (auto& tick : ticks_.take()) {
        if (is_new(tick->k)) ticks_seen_[tick->k] = {tick->last, tick->wall_epoch_ns};
      }
      for (auto& sample : sensors_.take()) {
        if (producer_of(*sample) == producer_ && is_new(tick_of(*sample))) {
          pending_sensors_.insert_or_assign(tick_of(*sample), std::move(sample));
        }
      }
      for (auto it = pending_sensors_.rbegin(); it != pending_sensors_.rend(); ++it) {
        const auto tick = ticks_seen_.find(it->first);
        if (tick == ticks_seen_.end()) continue;
        Step step;
        step.k = it->first;
        step.last = tick->second.first;
        step.wall_epoch_ns = tick->second.second;
        step.sensors = std::move(it->second);
        step.skipped = last_k_ ? step.k - *last_k_ - 1 : step.k;
        skipped_ += step.skipped;
        last_k_ = step.k;
        ticks_seen_.erase(ticks_seen_.begin(), ticks_seen_.upper_bound(step.k));
        pending_sensors_.erase(pending_sensors_.begin(), pending_sensors_.upper_bound(step.k));
        return step;
      }
      const auto waited = std::chrono::steady_clock::now() - started;
      if (waited >= watchdog_) {
        throw WatchdogExpired("realtime: no new Tick with its " + std::string(dds::TopicTraits<Sensor>::name) +
                              " for " + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(waited).count()) +
                              " s");
      }
      waitset_.wait(std::min<std::chrono::nanoseconds>(std::chrono::milliseconds(500), watchdog_ - waited));
    }
  }

  // Ticks skipped so far.
  std::uint64_t skipped() const { return skipped_; }

 private:
  bool is_new(TickIndex k) const { return !last_k_ || k > *last_k_; }

  const dds::Reader<shoal_msg_Tick>& ticks_;
  const dds::Reader<Sensor>& sensors_;
  ProducerId producer_;
  std::chrono::nanoseconds watchdog_;
  dds::WaitSet waitset_;
  std::map<TickIndex, std::pair<bool, std::int64_t>> ticks_seen_;  // k → (last, wall epoch)
  std::map<TickIndex, dds::Owned<Sensor>> pending_sensors_;
  std::optional<TickIndex> last_k_;
  std::uint64_t skipped_ = 0;
};

}  // namespace shoal::lockstep

#include "shoal/common/lockstep_dds_impl.hpp"
