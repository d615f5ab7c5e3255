#pragma once
// Realtime (DESIGN.md, "Realtime"): physics integrates each tick on time with the newest output
// of every agent it has, fresh or not. This is what it applied, and how it counts it. Pure: no
// DDS; the physics shell feeds it the AgentOutputs it takes.
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "shoal/common/agent_output.hpp"
#include "shoal/common/lockstep.hpp"
#include "shoal/physics_server/physics_step.hpp"

namespace shoal::physics {

// The newest AgentOutput of each producer, applied again in every tick until a newer one comes
// (an agent that skipped a tick, or answered late, keeps its last command).
class NewestOutputs {
 public:
  // A run of at least this many reused outputs of one producer is a `stale_outputs` event.
  static constexpr std::uint64_t kStaleEventTicks = 25;

  // Keeps the output of tick k when it is the newest of its producer (frame.id) so far.
  void add(lockstep::TickIndex k, AgentOutputFrame frame);
  // Every live producer has an output of tick k (or later).
  bool complete(lockstep::TickIndex k, const lockstep::LiveSet& live) const;
  // The newest output of every live producer that has sent one, by producer id (a live producer
  // without one is held by the core). Each is counted as fresh (of tick k or later), late
  // (newer than the one this producer had applied before, but of an earlier tick: an agent
  // behind a slow link answers every tick, a tick or two late) or reused (the one applied
  // before, again: the agent did not answer); a producer without one as missing. A run of
  // kStaleEventTicks or more reused outputs of one producer becomes one `stale_outputs` event
  // when it ends (a newer output, or the last tick): an agent that stalled, e.g. under SIGSTOP.
  std::vector<AgentOutputFrame> for_tick(lockstep::TickIndex k, const lockstep::LiveSet& live, double tick_s,
                                         bool last, std::vector<PhysicsEvent>& events);
  // A producer that left the live set: its outputs are not applied again.
  void forget(lockstep::ProducerId id);

  std::uint64_t fresh() const { return fresh_; }
  std::uint64_t late() const { return late_; }
  std::uint64_t reused() const { return reused_; }
  std::uint64_t missing() const { return missing_; }
  // [ticks] the largest k − (tick of the output) over the late outputs
  lockstep::TickIndex max_lag_ticks() const { return max_lag_ticks_; }

 private:
  struct StaleRun {
    lockstep::TickIndex first_k = 0;   // the run's first tick
    lockstep::TickIndex output_k = 0;  // the tick of the output applied again
    std::uint64_t ticks = 0;
  };
  std::map<lockstep::ProducerId, std::pair<lockstep::TickIndex, AgentOutputFrame>> newest_;
  std::map<lockstep::ProducerId, lockstep::TickIndex> applied_;  // the tick of the output applied last
  std::map<lockstep::ProducerId, StaleRun> stale_;
  std::uint64_t fresh_ = 0;
  std::uint64_t late_ = 0;
  std::uint64_t reused_ = 0;
  std::uint64_t missing_ = 0;
  lockstep::TickIndex max_lag_ticks_ = 0;
};

}  // namespace shoal::physics
