#pragma once
// The `inprocess` mode (DESIGN.md, "Time and the lockstep protocol", Modes; issue 6): the same
// cores as the DDS processes — physics, the acoustic channel, the ROSV and one agent per
// vehicle — composed in one process in the lockstep order, the channel in memory, the same
// recorder, no DDS. Tick k:
//   1. physics.begin_tick(k): sensors and truth at t_k;
//   2. channel.step(k) with the truth's positions and every AgentOutput{k−1}'s frames (by
//      producer); deliveries for tick k (empty at k = 0, as the process publishes them);
//   3. the ROSV and every vehicle agent step on their sensors and deliveries;
//   4. physics.finish_tick(k) with their outputs, sorted by producer id.
// The same scenario and seed give the same records as `lockstep`, bit for bit.
#include <filesystem>
#include <functional>

#include "shoal/common/scenario.hpp"
#include "shoal/physics_server/physics_core.hpp"
#include "shoal/rosv/rosv_agent.hpp"
#include "shoal/vehicle/vehicle_agent.hpp"

namespace shoal::deploy {

struct InprocessOptions {
  // the run folder; empty: no records (benchmarks)
  std::filesystem::path run_dir;
  // called every simulated second and after the last tick, with progress.json written
  std::function<void(const physics::RunProgress&)> on_progress;
  vehicle::VehicleAgentOptions agent;
};

struct InprocessResult {
  lockstep::TickIndex ticks = 0;
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double min_object_clearance_m = 0.0;
  std::uint64_t contact_rows = 0;
};

// Runs the scenario to its last tick. Throws what the cores throw.
InprocessResult run_inprocess(const Scenario& scenario, const InprocessOptions& options);


}  // namespace shoal::deploy
