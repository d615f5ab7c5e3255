#pragma once
// The DDS shell of one vehicle agent (DESIGN.md, "Time and the lockstep protocol", step 3):
// for each Tick{k}, once it holds its SensorFrame{k} and ModemDeliveries{k}, it runs the core
// and publishes one AgentOutput{id, k}; after the Tick with `last` it returns.
// run.mode realtime (DESIGN.md, "Modes"): on each SensorFrame (they come on wall time) it
// steps with whatever ModemDeliveries have arrived, possibly none, without waiting; ticks stay
// in order, and one that was overtaken before the agent got to it is skipped for the newest
// (skips are counted in the log).
#include <chrono>
#include <string>

#include "shoal/common/scenario.hpp"
#include "shoal/vehicle/vehicle_agent.hpp"

namespace shoal::vehicle {

struct AgentProcessOptions {
  int id = 1;                       // producer id i (vehicle index i − 1), 1..vehicles.count
  uint32_t domain_id = 0;
  std::string name;                 // instance name, as in Ready and ProcessExit
  std::chrono::nanoseconds watchdog = std::chrono::seconds(60);
  VehicleAgentOptions agent;
};

// Runs the agent to the last tick; returns the number of ticks run. Throws on a DDS error or
// when the watchdog ends a wait (lockstep::WatchdogExpired, naming who is missing).
uint32_t run_agent_process(const Scenario& scenario, const AgentProcessOptions& options);

}  // namespace shoal::vehicle
