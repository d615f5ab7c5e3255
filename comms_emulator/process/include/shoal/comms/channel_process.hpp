#pragma once
// The DDS shell of shoal-comms (DESIGN.md, "Processes" and "Time and the lockstep protocol",
// step 2): moves Tick, GroundTruth, AgentOutput and FaultCommand samples into the
// AcousticChannel core, and its outputs out as ModemDeliveries, FaultEvent and comms.csv.
// The core stays DDS-free; this is the only place where the two meet.
#include "shoal/common/process_options.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal::comms {

// Runs the channel in lockstep until the Tick with last = true; returns the exit code (0 after
// the last tick). Passes the start gate first: Ready once the Tick and GroundTruth readers see
// one writer each, the AgentOutput reader one writer per agent (ROSV + vehicles) and the
// ModemDeliveries writer one reader per agent.
// @throws DdsError, lockstep::WatchdogExpired, std::invalid_argument (a malformed sample)
int run_channel_process(const Scenario& scenario, const ProcessOptions& options);

}  // namespace shoal::comms
