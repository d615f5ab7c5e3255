#pragma once
// The lockstep barrier over DDS (DESIGN.md, "Time and the lockstep protocol"): the (producer,
// tick) of every lockstep sample, one writer per receiver partition, the exit monitor that turns
// ProcessExit into a smaller live set, and the barrier that waits for the expected samples. A
// barrier never substitutes a sample on wall time: a stalled but living producer is waited for,
// and only the long watchdog ends the wait, by aborting the run with the missing producers.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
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

// Files one drop: counted, and logged when it is the first of its (topic, producer, reason)
// (lockstep_dds/admission.hpp).
void file_drop(DropLedger& ledger, const Drop& drop);
// The FaultEvent (FAULT_SAMPLE_DROPPED) that puts the first drop of its reason in faults.csv
// (physics records every FaultEvent but its own): written at tick k (t_s) by the channel
// (reporter NO_PRODUCER) or by the agent whose producer id is `reporter`.
shoal_msg_FaultEvent drop_event(const Drop& drop, TickIndex k, double t_s, ProducerId reporter);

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

// The DDS partition a producer's own samples (AgentOutput, ModemTransmission) are written in,
// and the one pattern their readers take them all with. One partition per producer is what DDS
// Security's permissions can single out (they are per topic and partition, not per key): with
// --secure, vehicle i may write AgentOutput in from-i only (docs/security.md).
inline std::string producer_partition(ProducerId producer) { return "from-" + std::to_string(producer); }
inline constexpr const char* kEveryProducerPartition = "from-*";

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

class Roster;

// Knows every process by the Ready it published (the Roster), and which of them have exited:
// a ProcessExit counts only when the launcher's participant wrote it (issue 15).
class ExitMonitor {
 public:
  ExitMonitor(const dds::Participant& participant, Roster& roster, DropLedger& ledger);
  // Reads what has arrived; returns the producer ids that exited since the last call.
  std::vector<ProducerId> poll();
  // Every producer that has exited so far.
  const std::set<ProducerId>& exited() const { return exited_; }
  // "vehicle-2 (producer 2)", or "producer 2" for one that never said Ready.
  std::string describe(ProducerId producer) const;
  std::vector<dds_entity_t> conditions() const;

 private:
  Roster& roster_;
  dds::Topic<shoal_msg_ProcessExit> exit_topic_;
  dds::Reader<shoal_msg_ProcessExit> exits_;
  std::set<std::string> exited_processes_;
  std::set<ProducerId> exited_;
};

struct BarrierOptions {
  std::string what;                              // e.g. "AgentOutput", for messages
  std::chrono::nanoseconds watchdog = std::chrono::seconds(60);
  std::chrono::nanoseconds slice = std::chrono::milliseconds(500);  // how often the watchdog looks
  // Where samples beyond the window are filed (kOutsideWindow); none: they are dropped uncounted.
  DropLedger* ledger = nullptr;
  // The furthest tick past the awaited one a sample may be for: in lockstep no producer can be
  // more than one tick ahead of a barrier that waits for it (it needs that barrier's owner's
  // next samples first), so anything later is not the producer's and never becomes due.
  TickIndex max_ticks_ahead = 1;
  // A wait longer than this is a stall: Result::stalled names who was still missing then.
  std::chrono::nanoseconds stall = std::chrono::seconds(1);
  std::string source{};  // who writes them when one process does ("physics"), for messages
};

// Waits for one sample of tick k from every expected producer that is still alive.
template <class T>
class Barrier {
 public:
  struct Result {
    std::vector<dds::Owned<T>> samples;  // sorted by producer id
    std::vector<ProducerId> exited;      // expected producers found dead while waiting
    std::vector<ProducerId> stalled;     // still missing after options.stall (none: no stall)
    std::chrono::nanoseconds waited{0};  // the whole wait, in wall time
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
    const auto started = std::chrono::steady_clock::now();
    auto last_progress = started;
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
        if (tick > k + options_.max_ticks_ahead) {
          if (options_.ledger != nullptr) {
            file_drop(*options_.ledger,
                      Drop{.topic = dds::TopicTraits<T>::name,
                           .producer = producer,
                           .k = tick,
                           .reason = DropReason::kOutsideWindow,
                           .detail = "the barrier awaits tick " + std::to_string(k)});
          }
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
      if (result.stalled.empty() && std::chrono::steady_clock::now() - started >= options_.stall) result.stalled = missing;
      if (waiting_for.size() - missing.size() != have) {
        have = waiting_for.size() - missing.size();
        last_progress = std::chrono::steady_clock::now();
      }
      const auto waited = std::chrono::steady_clock::now() - last_progress;
      if (waited >= options_.watchdog) throw WatchdogExpired(watchdog_message(k, missing, waited));
      waitset_.wait(std::min<std::chrono::nanoseconds>(options_.slice, options_.watchdog - waited));
    }
    for (auto& [id, sample] : collector_.take(k, waiting_for)) result.samples.push_back(std::move(sample));
    result.waited = std::chrono::steady_clock::now() - started;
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


// ---- out-of-line members

template <class T>
void Barrier<T>::note_refused(typename SampleCollector<dds::Owned<T>>::Admission admission) {
  // A sample for a tick already handed over comes from a producer dropped from the live set
  // (it answered after its exit was seen); a second sample for one key is a protocol bug.
  if (admission == SampleCollector<dds::Owned<T>>::Admission::duplicate) {
    spdlog::error("{} barrier: a second sample for one (producer, tick) was refused", options_.what);
  } else {
    // The first one is worth a line; the rest are counted (stale()), not logged one by one.
    if (collector_.stale() == 1) {
      spdlog::info("{} barrier: a sample for a tick already handed over was dropped (further ones are counted)",
                   options_.what);
    }
  }
}

template <class T>
std::string Barrier<T>::watchdog_message(TickIndex k, const std::vector<ProducerId>& missing,
                                         std::chrono::nanoseconds waited) const {
  std::string names;
  for (ProducerId id : missing) {
    if (!names.empty()) names += ", ";
    names += exits_ != nullptr ? exits_->describe(id) : "producer " + std::to_string(id);
  }
  return options_.what + " barrier at tick " + std::to_string(k) + ": no progress for " +
         std::to_string(std::chrono::duration_cast<std::chrono::seconds>(waited).count()) +
         " s, still missing " + names + (options_.source.empty() ? "" : " from " + options_.source);
}

}  // namespace shoal::lockstep
