#pragma once
// Injected channel faults (DESIGN.md, "Processes": FaultCommand in, FaultEvent out; issue 5,
// "Faults"): cut a link one way or both, silence a node, override loss or latency, partition
// the nodes into groups — each for a duration or until cleared.
//
// Time is whole ticks: a fault takes effect at the first tick at or after its at_s and ends
// duration_s later, rounded up to whole ticks (at its end tick it no longer applies). The
// channel applies the state of tick k to every frame that goes on air in [t_k, t_{k+1}), so a
// fault window covers exactly the frames sent from its start tick up to its end tick.
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "shoal/common/acoustic/nodes.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal::comms {

// A fault to start or clear at run time (the core form of the FaultCommand topic; the process
// shell converts producer ids to node names).
struct FaultCommand {
  enum class Action { kStart, kClear };
  // identifies the fault for its events and a later clear; unique in the run. The scenario's
  // faults take 1..n (in their order), so commands use ids above the scenario's count.
  std::uint64_t fault_id = 0;
  Action action = Action::kStart;
  // kStart: what and when, with the scenario's rules (an at_s before the current tick means at
  // once; duration_s unset = until cleared). Ignored with kClear.
  Fault fault;
  // who asked: "scenario", "shoal fault", ... (goes into the event descriptions)
  std::string origin = "command";
};

// One FaultEvent (and a row of faults.csv): a fault took effect or ended, or a command was
// refused.
struct FaultEventRecord {
  std::uint64_t fault_id = 0;
  lockstep::TickIndex k = 0;
  // [s] t_k
  double t_s = 0.0;
  FaultKind kind = FaultKind::kCutLink;
  // true: took effect at k; false: ended at k (or refused)
  bool active = false;
  // a command that was not applied; description says why
  bool refused = false;
  // what, where and who, without commas (it may end up in a CSV cell)
  std::string description;
  bool operator==(const FaultEventRecord&) const = default;
};

// What one directed link src → dst is subject to at a tick.
struct LinkState {
  // id of the (lowest-numbered) active fault that cuts the link — cut_link, partition, or
  // silence_node of either end; 0 = not cut
  std::uint64_t cut_by = 0;
  FaultKind cut_kind = FaultKind::kCutLink;
  // [1] Bernoulli loss: comms.loss, else the link's override, else the last set_loss fault
  double loss = 0.0;
  // [s] extra one-way latency, likewise from extra_latency_s and set_latency
  double extra_latency_s = 0.0;
};

// The faults of one run: the scenario's schedule plus the commands that arrive, and the state
// of every link they give.
class FaultSchedule {
 public:
  explicit FaultSchedule(const Scenario& scenario);

  // Moves to tick k (k strictly increasing from one call to the next): ends the faults whose
  // window ends at k, starts those whose window starts at k, then applies `commands` in
  // order. Returns one event per change, in that order; a command that cannot be applied
  // (unknown node, id already used, nothing to clear, a value out of range) gives a refused
  // event and changes nothing.
  std::vector<FaultEventRecord> advance(lockstep::TickIndex k,
                                        std::span<const FaultCommand> commands);

  // The state at the last advanced tick. @pre src, dst < node_count()
  const LinkState& link(NodeId src, NodeId dst) const { return links_[src * node_count_ + dst]; }
  // Id of the active silence_node fault on `node` (lowest id), 0 when it is not silenced.
  std::uint64_t silenced_by(NodeId node) const { return silenced_by_[node]; }
  int node_count() const { return static_cast<int>(node_count_); }
  // Number of faults in effect now.
  int active_count() const;

 private:
  // A fault with node names resolved to ids; group_of[n] = partition group of node n
  // (nodes named in no group form one more group together).
  struct Resolved {
    FaultKind kind = FaultKind::kCutLink;
    std::optional<NodeId> src = std::nullopt;
    std::optional<NodeId> dst = std::nullopt;
    std::optional<NodeId> node = std::nullopt;
    bool both_ways = true;
    double loss = 0.0;
    double extra_latency_s = 0.0;
    std::vector<int> group_of;
  };
  struct Entry {
    Resolved fault;
    std::string description;
    lockstep::TickIndex start_k = 0;
    std::optional<lockstep::TickIndex> end_k = std::nullopt;
    bool active = false;
    bool done = false;
  };

  // The resolved fault, or why it is refused.
  std::optional<Resolved> resolve(const Fault& fault, std::string& why) const;
  std::string describe(const Resolved& fault, const std::string& origin) const;
  FaultEventRecord event(std::uint64_t id, lockstep::TickIndex k, FaultKind kind, bool active,
                         std::string description) const;
  void apply_command(lockstep::TickIndex k, const FaultCommand& command,
                     std::vector<FaultEventRecord>& events);
  void recompute_links();

  const CommsConfig comms_;
  const double tick_s_;
  const int vehicle_count_;
  const std::size_t node_count_;
  std::map<std::uint64_t, Entry> entries_;  // by fault id: the order faults are applied in
  std::vector<LinkState> links_;            // node_count² entries, row = src
  std::vector<std::uint64_t> silenced_by_;
};

}  // namespace shoal::comms
