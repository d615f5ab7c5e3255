#pragma once
// The DDS shell of the physics server (DESIGN.md, "Time and the lockstep protocol"): the
// leader of the lockstep. Start gate: its own endpoints matched, then every other process's
// Ready. Per tick k: PhysicsCore::begin_tick → GroundTruth{k} (with last and the agents whose
// AgentOutput{k−1} had frames), one SensorFrame per vehicle and RosvSensors (each in its
// receiver's partition), Tick{k, live, last}; PhysicsCore::record_pending; then every live
// AgentOutput{k} (the barrier, sorted by producer) → PhysicsCore::finish_tick (docs/lockstep.md). A ProcessExit of an agent shrinks the live set from the
// next tick; the channel's FaultEvents go to faults.csv. After the tick with `last` it returns.
//
// run.mode realtime (DESIGN.md, "Modes"): after the start gate it takes a wall epoch
// (CLOCK_REALTIME) and publishes Tick{k} (carrying the epoch) and the tick's samples at wall
// time epoch + t_k, on absolute deadlines. It waits for nobody: [t_k, t_{k+1}] is integrated
// with the newest AgentOutput each agent has published by then (older ticks' outputs are
// reused; an agent that has sent none yet is held), as soon as every live agent's output of
// tick k is in or when the integration must start to make the next deadline. The lateness of
// every Tick (the control-period jitter) is logged and written to <run_dir>/realtime_jitter.json
// (count, mean_ms, p50_ms, p99_ms, max_ms).
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "shoal/common/dds.hpp"
#include "shoal/common/scenario.hpp"
#include "shoal/physics_server/physics_core.hpp"

namespace shoal::physics {

struct PhysicsProcessOptions {
  std::uint32_t domain_id = 0;
  std::string name = "physics";
  std::filesystem::path run_dir;
  std::chrono::nanoseconds watchdog = std::chrono::seconds(60);
  // the instance names whose Ready the start gate waits for (besides its own); empty =
  // "comms", "rosv", "v0" … "v<n−1>" (the mission manifest's names)
  std::vector<std::string> peers;
};

// The default peer names for a scenario.
std::vector<std::string> default_peer_names(const Scenario& scenario);

// Runs to the last tick; returns the number of ticks run. Throws on a DDS error or when the
// watchdog ends a wait (lockstep::WatchdogExpired, naming who is missing).
std::uint32_t run_physics_process(const Scenario& scenario, const PhysicsProcessOptions& options);

}  // namespace shoal::physics
