#pragma once
// The DDS shell of shoal-rosv (DESIGN.md, "Time and the lockstep protocol", step 3): for each
// Tick{k}, once it holds RosvSensors{k} and ModemDeliveries{rosv, k}, it runs the RosvAgent
// core and publishes one AgentOutput{0, k}; after the Tick with `last` it returns.
// run.mode realtime (DESIGN.md, "Modes"): on each RosvSensors (they come on wall time) it steps
// with whatever ModemDeliveries have arrived, possibly none, without waiting; ticks stay in
// order, and one that was overtaken is skipped for the newest (skips are counted in the log).
#include <chrono>
#include <string>

#include "shoal/common/scenario.hpp"
#include "shoal/rosv/rosv_agent.hpp"

namespace shoal::rosv {

struct RosvProcessOptions {
  uint32_t domain_id = 0;
  std::string name = "rosv";        // instance name, as in Ready and ProcessExit
  std::chrono::nanoseconds watchdog = std::chrono::seconds(60);
  CodecConfig codec;                // the one every receiver decodes with
};

// Runs the agent to the last tick; returns the number of ticks run. Throws on a DDS error or
// when the watchdog ends a wait (lockstep::WatchdogExpired, naming who is missing).
uint32_t run_rosv_process(const Scenario& scenario, const RosvProcessOptions& options);

}  // namespace shoal::rosv
