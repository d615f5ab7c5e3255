#pragma once
// The pure part of the lockstep protocol (DESIGN.md, "Time and the lockstep protocol"): the
// interface every component core implements, the live set, and the bookkeeping of a barrier
// (which (producer, tick) samples are in, which are missing). No DDS here: runner.hpp steps
// the cores, lockstep_dds.hpp carries their samples between processes.
#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <span>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace shoal::lockstep {

using ProducerId = uint16_t;
using TickIndex = uint32_t;

// Every component core: inputs of tick k in, outputs of tick k out, no I/O of its own
// (common/runner.hpp moves them).
template <class Inputs, class Outputs>
class StepCore {
 public:
  using InputType = Inputs;
  using OutputType = Outputs;
  virtual ~StepCore() = default;
  virtual Outputs step(TickIndex k, const Inputs& inputs) = 0;
  // Called once tick k's outputs are out: work that may overlap the other components' steps on
  // them (physics writes its records here).
  virtual void after_send() {}
};

// The producers a tick waits for, kept sorted; physics announces it in every Tick.
class LiveSet {
 public:
  LiveSet() = default;
  LiveSet(std::initializer_list<ProducerId> ids) : ids_(ids) { normalise(); }
  explicit LiveSet(std::span<const ProducerId> ids) : ids_(ids.begin(), ids.end()) { normalise(); }

  bool contains(ProducerId id) const { return std::binary_search(ids_.begin(), ids_.end(), id); }
  // Removes id; returns whether it was there.
  bool erase(ProducerId id);
  const std::vector<ProducerId>& ids() const { return ids_; }
  size_t size() const { return ids_.size(); }
  bool empty() const { return ids_.empty(); }
  bool operator==(const LiveSet&) const = default;
  std::string to_string() const;

 private:
  void normalise();
  std::vector<ProducerId> ids_;
};

// What a barrier holds: samples keyed by (tick, producer). Samples of later ticks wait their
// turn; samples of a tick already handed over, or a second sample for a key, are refused and
// counted (they must never reach a core).
template <class Sample>
class SampleCollector {
 public:
  enum class Admission { accepted, duplicate, stale };

  Admission add(ProducerId producer, TickIndex k, Sample sample) {
    if (handed_over_any_ && k <= last_handed_over_) {
      ++stale_;
      return Admission::stale;
    }
    auto& slot = pending_[k];
    if (slot.contains(producer)) {
      ++duplicates_;
      return Admission::duplicate;
    }
    slot.emplace(producer, std::move(sample));
    return Admission::accepted;
  }

  std::vector<ProducerId> missing(TickIndex k, const LiveSet& expected) const {
    std::vector<ProducerId> out;
    const auto tick = pending_.find(k);
    for (ProducerId id : expected.ids()) {
      if (tick == pending_.end() || !tick->second.contains(id)) out.push_back(id);
    }
    return out;
  }

  bool complete(TickIndex k, const LiveSet& expected) const { return missing(k, expected).empty(); }

  // Hands over tick k's samples of the expected producers, sorted by producer id, and forgets
  // everything up to k (a sample of a producer that is no longer expected is dropped).
  std::vector<std::pair<ProducerId, Sample>> take(TickIndex k, const LiveSet& expected) {
    std::vector<std::pair<ProducerId, Sample>> out;
    auto tick = pending_.find(k);
    if (tick != pending_.end()) {
      for (auto& [id, sample] : tick->second) {
        if (expected.contains(id)) out.emplace_back(id, std::move(sample));
      }
    }
    pending_.erase(pending_.begin(), pending_.upper_bound(k));
    last_handed_over_ = k;
    handed_over_any_ = true;
    return out;
  }

  uint64_t duplicates() const { return duplicates_; }
  uint64_t stale() const { return stale_; }

 private:
  std::map<TickIndex, std::map<ProducerId, Sample>> pending_;
  TickIndex last_handed_over_ = 0;
  bool handed_over_any_ = false;
  uint64_t duplicates_ = 0;
  uint64_t stale_ = 0;
};

// ---- samples nobody may act on (issue 15, docs/reliability.md) ---------------------------

// Why a lockstep sample was dropped before any core saw it.
enum class DropReason {
  kForeignWriter,    // not written by the process the start gate bound to its producer
  kUnknownProducer,  // a producer id (or role) no process in the run has
  kMalformed,        // a non-finite value, or a sequence beyond its bound
  kOutsideWindow,    // a tick beyond the one the barrier can next hand over
  kOtherRun,         // a FaultCommand for another run's folder (FaultCommand.run)
};
const char* to_string(DropReason reason);

// One dropped sample: of which topic, claiming which producer and tick, and why.
struct Drop {
  std::string topic;
  ProducerId producer = 0;
  TickIndex k = 0;
  DropReason reason = DropReason::kForeignWriter;
  std::string detail;  // "written by participant 0110…", "thrust[2] is nan"
};

// Every drop of a process, counted per (topic, producer, reason). The first drop of a (topic,
// producer, reason) is the one worth a log line; the first of each reason the one worth a
// FaultEvent.
class DropLedger {
 public:
  struct Firsts {
    bool of_reason = false;                // no drop of this reason before
    bool of_topic_producer_reason = false;  // no drop of this (topic, producer, reason) before
  };
  Firsts add(const Drop& drop);
  uint64_t count(const std::string& topic, ProducerId producer, DropReason reason) const;
  uint64_t total() const { return total_; }
  // "AgentOutput producer 1 foreign_writer: 500; …", for a process's last log line.
  std::string summary() const;
  // The drops that were the first of their reason, not yet taken (for FaultEvents).
  std::vector<Drop> take_firsts_of_reason();

 private:
  std::map<std::tuple<std::string, ProducerId, DropReason>, uint64_t> counts_;
  std::vector<DropReason> reasons_seen_;
  std::vector<Drop> untaken_firsts_;
  uint64_t total_ = 0;
};

}  // namespace shoal::lockstep
