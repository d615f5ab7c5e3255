#pragma once
// The DDS shell of shoal-comms (DESIGN.md, "Processes" and "Time and the lockstep protocol",
// step 2): moves GroundTruth, the agents' frames (ModemTransmission in lockstep, AgentOutput and
// Tick in realtime; docs/lockstep.md) and FaultCommand samples into the AcousticChannel core,
// and its outputs out as ModemDeliveries, FaultEvent and comms.csv. The core stays DDS-free;
// this is the only place where the two meet.
#include "shoal/common/process_options.hpp"
#include "shoal/common/scenario.hpp"

namespace shoal::comms {

// Runs the channel until the tick with last = true; returns the exit code (0 after the last
// tick). Passes the start gate first: Ready once the GroundTruth reader (and in realtime the
// Tick reader) sees one writer, the ModemTransmission reader (realtime: AgentOutput) one writer
// per agent (ROSV + vehicles) and each receiver's ModemDeliveries writer its reader.
//
// run.mode lockstep: step k once GroundTruth{k} and the ModemTransmission{k−1} of every agent
// GroundTruth{k} names are in (usually none).
//
// run.mode realtime (DESIGN.md, "Modes"): the core runs one tick ahead of the wall clock on
// the samples as they arrive — step j once Tick{j−1}, GroundTruth{j−1} (its positions moved on
// by each body's velocity to t_j) and every live AgentOutput{j−1} are in, or a quarter tick
// after t_{j−1} without the missing outputs — and each delivery is published once wall time
// >= epoch + t_rx (the epoch from Tick). The delivery error (publish wall time − (epoch + t_rx))
// is logged and written to <run_dir>/comms_realtime.json (count, mean_ms, p50_ms, p99_ms,
// max_ms).
// @throws DdsError, lockstep::WatchdogExpired, std::invalid_argument (a malformed sample)
int run_channel_process(const Scenario& scenario, const ProcessOptions& options);

}  // namespace shoal::comms
