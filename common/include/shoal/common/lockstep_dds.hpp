#pragma once
// The lockstep protocol over DDS (DESIGN.md, "Time and the lockstep protocol"): the Ready
// start gate, the exit monitor that turns ProcessExit into a smaller live set, and the
// barrier that waits for the expected (producer, tick) samples. A barrier never substitutes a
// sample on wall time: a stalled but living producer is waited for, and only the long
// watchdog ends the wait, by aborting the run with the names of the missing producers.
#include <chrono>
#include <map>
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
inline ProducerId producer_of(const shoal_msg_Tick&) { return 0; }
inline ProducerId producer_of(const shoal_msg_RosvSensors&) { return 0; }
inline ProducerId producer_of(const shoal_msg_GroundTruth&) { return 0; }
template <class T>
TickIndex tick_of(const T& s) {
  return s.k;
}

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
    for (;;) {
      for (auto& sample : reader_.take()) {
        const ProducerId producer = producer_of(*sample);
        const TickIndex tick = tick_of(*sample);
        const auto admission = collector_.add(producer, tick, std::move(sample));
        if (admission != SampleCollector<dds::Owned<T>>::Admission::accepted) note_refused(admission);
      }
      if (exits_ != nullptr) {
        exits_->poll();
        for (ProducerId id : exits_->exited()) {
          if (waiting_for.erase(id)) result.exited.push_back(id);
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

 private:
  void note_refused(typename SampleCollector<dds::Owned<T>>::Admission admission);
  std::string watchdog_message(TickIndex k, const std::vector<ProducerId>& missing,
                               std::chrono::nanoseconds waited) const;

  const dds::Reader<T>& reader_;
  ExitMonitor* exits_;
  BarrierOptions options_;
  dds::WaitSet waitset_;
  SampleCollector<dds::Owned<T>> collector_;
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

}  // namespace shoal::lockstep

#include "shoal/common/lockstep_dds_impl.hpp"
