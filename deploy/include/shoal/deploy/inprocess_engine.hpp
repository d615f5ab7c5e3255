#pragma once
// The `inprocess` mode (DESIGN.md, "Time and the lockstep protocol", Modes; issue 6): the same
// cores as the DDS processes — physics, the acoustic channel, the ROSV and one agent per
// vehicle — each behind the same runner (common/runner.hpp) as in its process, over the
// in-process transport (inprocess_transport.hpp) instead of DDS, in one thread: a core steps as
// soon as its inputs are in, so a tick runs physics, the channel, the agents, physics again, as
// the data dictates. The same scenario and seed give the same records as `lockstep`, bit for bit.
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
